# Cycle driver (model `pi`): tracks the target speed within the +-2 km/h of UN R83 / GTR 15.
model: pi
preview_s: 0.8                 # look-ahead of the target for the feed-forward acceleration
kp_per_s: 0.8                  # acceleration per speed error
ki_per_s2: 0.15
integrator_limit_mps2: 0.5
accel_pedal_rate_per_s: 4.0    # full pedal in 0.25 s
brake_pedal_rate_per_s: 4.0
standstill_brake_pedal: 0.25
launch_lead_s: 0.6             # starts driving away this long before the target moves
gear_lead_s: 0.3               # shifts this long before a prescribed gear change
gears: cycle
shift:
  clutch_open_s: 0.15
  neutral_s: 0.20
  clutch_close_s: 0.30
clutch_vs_engine_speed:        # drive-away: clutch pedal vs engine speed (thesis fig 3.14)
  x: [650, 750, 900, 1100, 1400, 1700]
  values: [0.75, 0.62, 0.55, 0.48, 0.40, 0.30]
clutch_lockup_rpm: 1050        # in 1st/2nd gear, release the clutch once the road speed gives this
clutch_release_s: 0.5
declutch_margin_rpm: 100       # clutch down when the road speed falls below idle + this
stop_time_constant_s: 0.6        # firm stop when the target is at rest
