nedc:
  co2_g_per_km: 165.46810683914762
  distance_km: 11.023379896479657
  fuel_mass_g: 587.3839809552337
  traction_energy_pos_J: 4171841.7738403184
wltc_3b:
  co2_g_per_km: 158.76828283143024
  distance_km: 23.271722586516546
  fuel_mass_g: 1189.8310673498581
  traction_energy_pos_J: 10380283.136269903
