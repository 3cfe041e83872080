# An oblique (45 degree) converging encounter on a near-collision course.
name: crossing_oblique
description: 45 degree converging encounter, 30 m miss, low jitter
engagement:
  encounter:
    encounter_angle_deg: 45
    ownship_speed_mps: 26
    intruder_speed_mps: 25
    horizontal_miss_m: 30
    vertical_miss_m: 10
    time_to_cpa_s: 60
  duration_s: 57
jitter:
  level: low
