# YAML anchors and aliases.
name: &n anchors
description: *n
scene:
  clouds:
    - &layer {altitude_m: 800, coverage: 0.5, contrast: 0.3}
    - *layer
