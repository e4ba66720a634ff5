# NEDC, warm, with the map engine whose tables come from the crank-angle engine's bench sweep:
# compare with nedc_warm_crank.yaml (`vcal compare`).
base: nedc_warm_map.yaml
run:
  name: nedc_warm_map_from_bench
  description: reference car, NEDC, map engine derived from the crank-angle engine
engine: ../engines/ref_2l0_tgdi_map_from_bench.yaml
