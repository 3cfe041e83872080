# Engagement 1's geometry with low jitter (0-1 px/frame): the clean reference case, and
# the low-jitter baseline (ΔDSNR_0) of the rule of thumb.
name: head_on_low_jitter
description: Paper engagement 1 geometry, low jitter
engagement_preset: paper1_head_on
jitter:
  level: low
scene:
  clouds:
    - {altitude_m: 1500, coverage: 0.3, contrast: 0.2}
