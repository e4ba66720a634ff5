# Reference car on the WLTC class 3b, warm start, map-based engine and basic ECU; gears by the
# driver's shift rule.
base: nedc_warm_map.yaml
run:
  name: wltc3b_warm_map
  description: reference car, WLTC class 3b, warm engine, black-box engine map, rule-based gears
cycle:
  model: wltc
  wltc_class: "3b"
driver: ../drivers/shift_rule_driver.yaml
