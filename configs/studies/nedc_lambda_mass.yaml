# Example calibration study: lambda target and vehicle mass over the first 300 s of the
# NEDC (four ECE-15 urban elementary cycles), map-based engine and basic ECU.
# Run:    vcal sweep configs/studies/nedc_lambda_mass.yaml -o results/nedc_lambda_mass
# Report: vcal sweep report results/nedc_lambda_mass
study:
  name: nedc_lambda_mass
  description: CO2 and speed tracking vs lambda target and test mass, NEDC urban part
  base_run: ../runs/nedc_warm_map.yaml
  overrides:
    run.duration_s: 300            # ECE-15 part only, to keep the example short
factors:
  - path: ecu.lambda_target
    levels: [0.95, 1.0, 1.05]      # +-5 % around stoichiometric (lean/rich calibration window)
  - path: vehicle.mass_kg
    range: [1330, 1480]            # unladen + 50 kg .. + 200 kg (UN R83 inertia classes around 1380 kg)
    n_levels: 3
design:
  kind: full_factorial             # 9 variants
responses: [co2_g_per_km, fuel_l_per_100km, trace_rmsse_kmh]
