# The paper's engagement 1 (Lai, Mejias & Ford 2011, Fig. 6-7, Table III): head-on,
# 51 m/s closing, ~2 km apart at the start, ~450 m AMSL over farmland, Boomerang target,
# moderate residual jitter (the paper's compensated footage). Paper: HMM 412 m, Viterbi 425 m.
name: engagement1_head_on
description: Paper engagement 1, head-on at 51 m/s closing, moderate jitter
engagement_preset: paper1_head_on
jitter:
  level: moderate
scene:
  clouds:
    - {altitude_m: 1500, coverage: 0.3, contrast: 0.2}
