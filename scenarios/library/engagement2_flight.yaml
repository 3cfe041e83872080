# The paper's engagement 2 the way the paper flew it (§4.2.1, Table III): raw extreme
# jitter, compensated by the image method before detection (see engagement1_flight.yaml).
# Paper: HMM 562 m, Viterbi 564 m.
name: engagement2_flight
description: Paper engagement 2, head-on, raw extreme jitter compensated by the image method
engagement_preset: paper2_head_on
jitter:
  level: extreme
  model: band_limited
stabilization:
  method: image
scene:
  sun: {azimuth_deg: 300, elevation_deg: 40}
  clouds:
    - {altitude_m: 1800, coverage: 0.25, contrast: 0.2}
