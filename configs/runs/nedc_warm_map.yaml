# Default case: reference car on the NEDC, warm start, map-based engine and basic ECU.
run:
  name: nedc_warm_map
  description: reference car, NEDC with prescribed gears, warm engine, black-box engine map
  start: warm
  boundary:
    ambient_pressure_Pa: 101325
    ambient_temperature_K: 298.15   # NEDC test cell 20-30 degC
    coolant_temperature_K: 363.15
    oil_temperature_K: 363.15
    auxiliary_torque_Nm: 2.0        # alternator and pumps at low electrical load
cycle:
  model: nedc
engine: ../engines/ref_2l0_tgdi_map.yaml
vehicle: ../vehicles/premium_small_6mt.yaml
ecu: ../ecu/basic.yaml
driver: ../drivers/cycle_driver.yaml
output:
  speed_tolerance_kmh: 2.0          # UN R83 trace tolerance
