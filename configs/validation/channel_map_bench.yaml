# Channel map of a test-bench / vehicle measurement (ECU measurement tool + bench
# automation), MDF4 channel names in the style of the usual ECU labels. Measured name ->
# vcal signal; `unit` only where the file carries none (here every channel has its unit).
# time.offset_s lines the measurement up with the run (added to the measured time).
description: reference car on the chassis/engine bench, NEDC; ECU labels and bench channels
time:
  offset_s: 0.0
channels:
  VFZG: v_vehicle_mps          # vehicle speed [km/h]
  VSOLL: v_target_mps          # driver's aid target speed [km/h]
  NMOT: n_engine_rpm           # engine speed [rpm]
  MD_IST: torque_engine_Nm     # brake torque, bench torque flange [Nm]
  MD_SOLL: torque_request_Nm   # ECU desired brake torque [Nm]
  ML: m_dot_air_kg_s           # air mass flow, hot-film sensor [kg/h]
  MKR: m_dot_fuel_kg_s         # fuel mass flow, bench fuel balance [g/s]
  LAMSONI: lambda_sensed       # lambda probe [-]
  LAMSOLL: lambda_target       # lambda setpoint [-]
  B_SA: fuel_cut               # overrun fuel cut-off flag [-]
  PWG: pedal_accel             # accelerator pedal [%]
  BREMSE: pedal_brake          # brake pedal [%]
  KUPPLUNG: pedal_clutch       # clutch pedal [%]
  GANG: gear                   # engaged gear [-]
