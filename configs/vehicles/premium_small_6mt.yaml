# Reference vehicle (thesis table 4.1): premium small car, 6-speed manual, front-wheel drive,
# unladen mass 1280 kg. Values not in the thesis are typical of this class; each line says why.
model: longitudinal
mass_kg: 1380                  # unladen 1280 kg (thesis) + 100 kg: UN R83 reference mass convention
driveline_inertia_kg_m2: 0.10  # differential + drive shafts, reflected to the wheels
step_s: 1.0e-3                 # driveline integration step (10 steps per ECU tick)
wheel:
  rolling_radius_m: 0.308      # 225/45 R17: 0.317 m unloaded radius, ~3 % tire deflection
  inertia_kg_m2: 3.6           # 4 x ~0.9 kg m^2 (17" alloy wheel, tire, hub, brake disc)
  slip_stiffness: 15.0         # longitudinal stiffness ~15 x normal load per unit slip (passenger-car tires)
  friction_coefficient: 1.0    # dry asphalt
  driven_axle_load_share: 0.60 # front-wheel drive, transverse engine: ~60 % of the weight on the front axle
road_load:
  model: physical
  rolling_coefficient: 0.0095  # EU tire label class C (7.8-9.0 N/kN) to D: 9.5 N/kN
  drag_coefficient: 0.29       # premium hatchbacks of this size: 0.28-0.31
  frontal_area_m2: 2.20        # ~1.76 m wide x 1.42 m high x 0.88 fill factor
gearbox:                       # 6-speed manual behind a 320 N m engine (GS6-17 type ratios)
  ratios: [4.110, 2.315, 1.542, 1.179, 1.000, 0.846]
  efficiencies: [0.965, 0.970, 0.975, 0.975, 0.985, 0.975]  # mesh + bearing losses; 5th direct drive
  input_inertias_kg_m2: [0.014, 0.012, 0.011, 0.010, 0.010, 0.010]  # disc + input side per gear
  neutral_inertia_kg_m2: 0.008 # clutch disc + input shaft, gear not engaged
final_drive:
  ratio: 3.077                 # 6th gear at 120 km/h: 2690 1/min
  efficiency: 0.975
clutch:
  max_torque_Nm: 480           # 1.5 x the engine's 320 N m (usual clutch reserve)
  capacity_vs_pedal:           # share of capacity vs pedal travel (0 released .. 1 floored); bite ~0.65
    x: [0.0, 0.2, 0.4, 0.55, 0.7, 1.0]
    values: [1.0, 0.95, 0.6, 0.22, 0.0, 0.0]
damper:                        # dual-mass flywheel
  stiffness_Nm_per_rad: 460    # arc springs ~8 N m/deg
  damping_Nm_s_per_rad: 3.0
  secondary_inertia_kg_m2: 0.05  # DMF secondary side + clutch cover
brakes:
  max_torque_Nm: 6000          # all wheels at full pedal (above the tire limit of ~4200 N m at 1 g)
