# The intruder 120 m below the camera aircraft: seen against the field patchwork, the
# hardest background for the CMO stage.
name: below_horizon_terrain
description: Head-on, intruder 120 m below (seen against terrain), low jitter
engagement:
  encounter:
    encounter_angle_deg: 0
    ownship_speed_mps: 26
    intruder_speed_mps: 25
    horizontal_miss_m: 20
    vertical_miss_m: -120
    time_to_cpa_s: 40
  duration_s: 42
jitter:
  level: low
camera:
  mount: {pitch_deg: -4}
