# A right-angle crossing that is not a collision course: the intruder crosses the image
# from right to left 300 m ahead.
name: crossing_right_angle
description: Right-angle crossing 300 m ahead, low jitter
engagement:
  encounter:
    encounter_angle_deg: 90
    ownship_speed_mps: 26
    intruder_speed_mps: 25
    horizontal_miss_m: -300
    vertical_miss_m: 10
    time_to_cpa_s: 40
  duration_s: 38
jitter:
  level: low
