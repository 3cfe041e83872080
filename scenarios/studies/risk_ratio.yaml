# The risk ratio of the paper's detector in a closed detect-and-avoid loop (docs/daa.md):
# encounters sampled from MIT Lincoln Laboratory's correlated encounter model (importance
# sampled towards small miss distances; each case carries its weight), each flown
# equipped (detector -> tracker -> alert -> avoidance) and unequipped with the same seed.
#
# Two tiers on the same encounters (stream 2015, never used to fit anything):
#   image       rendered frames through the detectors (seconds per encounter)
#   parametric  the sensor model fitted by `daasim fit-sensor scenarios/studies/
#               sensor_fit.yaml` on streams 101/202 (assets/sensor_models/default.json)
# and the parametric tier alone on many more encounters (`parametric_large`).
#
# Default size: 20 + 20 + 2000 encounters, a few minutes on two cores.
#   daasim sweep scenarios/studies/risk_ratio.yaml --out out/risk_ratio
#   daasim report out/risk_ratio
name: risk_ratio
description: Risk ratio and loss-of-well-clear ratio, image-in-the-loop and parametric tiers
base: ../library/encounter_model_daa.yaml
seed: 2015
set:
  encounter_model.seed: 2015
parts:
  - name: image
    set: {daa.sensor: image}
    grid:
      encounter_model.sample: {start: 0, stop: 19, step: 1}
  - name: parametric
    set: {daa.sensor: parametric}
    grid:
      encounter_model.sample: {start: 0, stop: 19, step: 1}
  - name: parametric_large
    set: {daa.sensor: parametric}
    grid:
      encounter_model.sample: {start: 0, stop: 1999, step: 1}
