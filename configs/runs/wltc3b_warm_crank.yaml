# Reference car on the WLTC class 3b, warm start, crank-angle engine, rule-based gears.
base: wltc3b_warm_map.yaml
run:
  name: wltc3b_warm_crank
  description: reference car, WLTC class 3b, warm engine, crank-angle engine, rule-based gears
engine: ../engines/ref_2l0_tgdi.yaml
ecu: ../ecu/basic_crank_angle.yaml
