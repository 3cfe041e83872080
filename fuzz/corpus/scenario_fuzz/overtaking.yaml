# Overtaking: the camera aircraft catches a slower intruder from behind (8 m/s closing).
name: overtaking
description: Overtaking a slower intruder from behind, low jitter
engagement:
  encounter:
    encounter_angle_deg: 180
    ownship_speed_mps: 30
    intruder_speed_mps: 22
    horizontal_miss_m: 15
    vertical_miss_m: 10
    time_to_cpa_s: 120
  duration_s: 115
jitter:
  level: low
