# A climbing intruder: head-on, the intruder climbs through the camera aircraft's level
# from 60 m below, so it rises from the terrain into the sky during the run.
name: climbing_intruder
description: Head-on with the intruder climbing at 1.5 m/s, low jitter
engagement:
  encounter:
    encounter_angle_deg: 0
    ownship_speed_mps: 26
    intruder_speed_mps: 25
    horizontal_miss_m: 20
    vertical_miss_m: 0
    intruder_climb_mps: 1.5
    time_to_cpa_s: 40
  duration_s: 42
jitter:
  level: low
