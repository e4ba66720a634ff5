# Basic ECU calibration (model `basic`) for the reference engine.
model: basic
task_period_s: 0.01            # ECU task period (thesis 3.5)
pedal_map:
  include: basic_pedal_map.yaml
idle:
  speed_rpm: 700               # thesis table 4.1
  kp_Nm_per_rpm: 0.10
  ki_Nm_per_rpm_s: 0.30
  integrator_max_Nm: 40.0
  integrate_below_rpm_above_idle: 300
fuel_cut:
  cut_off_above_rpm: 1300      # overrun fuel cut-off only well above idle
  re_entry_below_rpm: 1050     # re-entry speed
  delay_s: 0.5
  pedal_threshold: 0.01
speed_limiter:
  max_speed_rpm: 6500
  gain_Nm_per_rpm: 0.5
lambda_target: 1.0             # homogeneous stoichiometric operation (thesis table 4.1)
