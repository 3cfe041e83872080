# A Cessna-172-size intruder (11 m span) head-on from 6 km: the Carnie et al. (2006)
# detection-range reference in NOTES.md, from the air.
name: cessna_long_range
description: Cessna 172 intruder head-on from 6 km, 100 m/s closing, low jitter
engagement:
  encounter:
    encounter_angle_deg: 0
    ownship_speed_mps: 40
    intruder_speed_mps: 60
    horizontal_miss_m: 50
    vertical_miss_m: 30
    time_to_cpa_s: 60
  duration_s: 58
intruder:
  airframe: cessna172
jitter:
  level: low
