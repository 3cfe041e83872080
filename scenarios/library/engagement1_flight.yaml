# The paper's engagement 1 the way the paper flew it (§4.2.1, Table III): the raw footage
# jittered at > 4 px/frame, and a translational compensation stage (Lucas-Kanade optical
# flow with template matching) brought it down to a moderate residual before detection.
# Here: band-limited small-UAV jitter in the extreme band (airframe vibration plus gusts),
# stabilisation by the image method. Paper: HMM 412 m, Viterbi 425 m. The comparison is in
# docs/validation.md ("Table III the paper's way").
name: engagement1_flight
description: Paper engagement 1, head-on, raw extreme jitter compensated by the image method
engagement_preset: paper1_head_on
jitter:
  level: extreme
  model: band_limited
stabilization:
  method: image
scene:
  clouds:
    - {altitude_m: 1500, coverage: 0.3, contrast: 0.2}
