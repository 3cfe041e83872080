# The paper's engagement 3 (Fig. 9, Table III): right-angle crossing, moderate jitter.
# Paper: HMM 881 m, Viterbi 893 m. The preset (docs/sim.md, "Engagement 3"): ownship
# 26 m/s, intruder 12 m/s so that its collision bearing atan(12/26) = 24.8 deg stays in
# the forward camera's view; it passes 90 m ahead, 20 m above. In view from 2 km, image
# rate <= 1 px/frame beyond 442 m (0.26 px/frame at the paper's ~890 m).
name: engagement3_right_angle
description: Paper engagement 3, right-angle crossing, moderate jitter
engagement_preset: paper3_right_angle
jitter:
  level: moderate
scene:
  clouds:
    - {altitude_m: 1500, coverage: 0.3, contrast: 0.2}
