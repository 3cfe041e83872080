# Engagement 1 in haze: 5 km meteorological visibility.
name: hazy_5km
description: Paper engagement 1 geometry in 5 km visibility, low jitter
engagement_preset: paper1_head_on
jitter:
  level: low
scene:
  atmosphere: {visibility_km: 5}
