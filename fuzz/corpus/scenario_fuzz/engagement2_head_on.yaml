# The paper's engagement 2 (Fig. 8, Table III): head-on, 53 m/s closing, moderate jitter.
# Paper: HMM 562 m, Viterbi 564 m.
name: engagement2_head_on
description: Paper engagement 2, head-on at 53 m/s closing, moderate jitter
engagement_preset: paper2_head_on
jitter:
  level: moderate
scene:
  sun: {azimuth_deg: 300, elevation_deg: 40}
  clouds:
    - {altitude_m: 1800, coverage: 0.25, contrast: 0.2}
