# The paper's engagement 3 the way the paper flew it (§4.2.1, Table III): right-angle
# crossing (the preset of engagement3_right_angle.yaml, docs/sim.md), raw extreme jitter,
# compensated by the image method before detection. Paper: HMM 881 m, Viterbi 893 m.
name: engagement3_flight
description: Paper engagement 3, right angle, raw extreme jitter compensated by the image method
engagement_preset: paper3_right_angle
jitter:
  level: extreme
  model: band_limited
stabilization:
  method: image
scene:
  clouds:
    - {altitude_m: 1500, coverage: 0.3, contrast: 0.2}
