# The paper's engagement 3 (Fig. 9, Table III): right-angle crossing, moderate jitter.
# Paper: HMM 881 m, Viterbi 893 m. (See docs/sim.md for why the crossing passes 400 m
# ahead: a forward camera cannot hold a right-angle collision-course target in view.)
name: engagement3_right_angle
description: Paper engagement 3, right-angle crossing, moderate jitter
engagement_preset: paper3_right_angle
jitter:
  level: moderate
scene:
  clouds:
    - {altitude_m: 1500, coverage: 0.3, contrast: 0.2}
