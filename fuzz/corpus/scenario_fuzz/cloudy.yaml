# Engagement 1 against broken cloud: two layers, the lower one near the camera's level,
# so the intruder is seen against cloud edges (the clutter CMO has to reject).
name: cloudy
description: Paper engagement 1 geometry against broken cloud, low jitter
engagement_preset: paper1_head_on
jitter:
  level: low
scene:
  clouds:
    - {altitude_m: 600, coverage: 0.55, contrast: 0.35, feature_size_m: 500}
    - {altitude_m: 2000, coverage: 0.4, contrast: 0.2}
