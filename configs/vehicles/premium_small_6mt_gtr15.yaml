# GTR 15 vehicle data of the reference car (thesis table 4.1), for the WLTC class, downscaling
# and the Annex 2 gear calculation. Every value is derived from the run configs:
# configs/engines/ref_2l0_tgdi_map.yaml (engine) and configs/vehicles/premium_small_6mt.yaml.
name: premium_small_6mt
description: reference car, 2.0 l TGDI 170 kW, 6-speed manual, front-wheel drive
rated_power_kW: 170.0          # thesis table 4.1: 170 kW at 5200-6000 1/min (map: 170.0 kW there)
rated_speed_rpm: 5200          # lowest speed of the rated-power range (thesis table 4.1)
idle_speed_rpm: 700            # thesis table 4.1; engine map idle_speed_rpm
test_mass_kg: 1380             # vehicle file mass_kg (unladen 1280 kg + 100 kg)
mass_in_running_order_kg: 1355 # unladen 1280 kg (thesis) + 75 kg driver (GTR 15 §3.2.5 convention)
road_load:                     # from the vehicle file's physical road load, 25 degC, 1 atm
  f0_N: 128.57                 # c_r m g = 0.0095 x 1380 kg x 9.80665 m/s^2
  f1_N_per_kmh: 0.0            # the physical model has no linear term
  f2_N_per_kmh2: 0.02914       # 0.5 rho cd A / 3.6^2, rho = 1.1839 kg/m^3, cd 0.29, A 2.20 m^2
# (n/v)_i = i_gear i_final 60 / (2 pi r 3.6): ratios 4.110 2.315 1.542 1.179 1.000 0.846,
# final drive 3.077, rolling radius 0.308 m (vehicle file)
n_per_v_rpm_per_kmh: [108.915, 61.347, 40.863, 31.243, 26.500, 22.419]
full_load:                     # P = T n pi / 30 from the engine map's full_load_torque_Nm
  speed_rpm: [700, 1000, 1250, 1500, 2000, 2500, 3000, 3500, 4000, 4500, 4800, 5200, 5600, 6000, 6500]
  power_kW: [11.00, 24.09, 41.89, 50.27, 67.02, 83.78, 100.53, 117.29, 134.04, 150.80, 160.85, 170.01, 170.01, 170.02, 156.56]
safety_margin_percent: 10      # GTR 15 Annex 2 §3.4
