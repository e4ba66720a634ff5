# Reference car on the NEDC, warm start, with the crank-angle engine and the basic ECU's air path.
base: nedc_warm_map.yaml
run:
  name: nedc_warm_crank
  description: reference car, NEDC with prescribed gears, warm engine, crank-angle engine
engine: ../engines/ref_2l0_tgdi.yaml
ecu: ../ecu/basic_crank_angle.yaml
