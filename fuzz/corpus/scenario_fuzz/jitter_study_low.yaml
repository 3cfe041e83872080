# The paper's jitter study (§4.1, Tables I-II): a large, distinct target (6-10 px) at
# low jitter. The intruder flies ahead of the camera aircraft at a near-constant
# ~270 m (1 m/s closing), so its projected span stays ~8 px for the whole run.
name: jitter_study_low
description: Jitter study, large distinct target (~8 px), low jitter
engagement:
  trajectory: encounter
  encounter:
    encounter_angle_deg: 180
    ownship_speed_mps: 26
    intruder_speed_mps: 25
    horizontal_miss_m: 12
    vertical_miss_m: 8
    time_to_cpa_s: 270
    ownship_altitude_m: 450
    ownship_heading_deg: 60
  duration_s: 20
jitter:
  level: low
  model: independent
scene:
  clouds:
    - {altitude_m: 1500, coverage: 0.3, contrast: 0.2}
  # Sensor noise is the one value chosen against the paper's outcome (docs/validation.md):
  # read noise 3.5 DN (default 1) makes both filters lose the target at extreme jitter,
  # as in the paper, while both still track it at low jitter.
  sensor:
    read_noise_dn: 3.5
