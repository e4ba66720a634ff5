# The reference engine as a black-box `map` engine derived from the crank-angle engine on the
# virtual bench (docs/engine_bench.md): the fast baseline of the thesis (fig 2.6) with tables
# from the physical model instead of the Willans-type balance of ref_2l0_tgdi_map.yaml.
include:
  - ref_2l0_tgdi_map.yaml          # inertia, speeds, time constants, friction factor vs oil
  - ref_2l0_tgdi_bench_map.yaml    # full-load, NA, drag, minimum fired torque, fuel flow (from the bench)
fuel:                              # the bench's fuel: iso-octane (NASA data via Cantera)
  name: iso-octane
  lower_heating_value_J_per_kg: 4.465e7
  density_kg_per_m3: 692.0
  carbon_mass_fraction: 0.8407     # 8 x 12.011 / 114.23
  stoich_air_fuel_ratio: 15.13
