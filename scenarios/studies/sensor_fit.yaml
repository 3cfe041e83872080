# The parametric tier's sensor model (docs/daa.md, docs/surrogate.md): image-in-the-loop
# runs of correlated-model encounters, their frames the training rows.
#   daasim fit-sensor scenarios/studies/sensor_fit.yaml --out out/sensor_fit
# "train" is fitted, "validate" measures the fit on other encounters. Both use encounter
# streams (seeds 101, 202) that no reported study uses: risk_ratio.yaml reports on stream
# 2015. The shipped fit, assets/sensor_models/default.json, is this command's output.
name: sensor_fit
description: Training and held-out encounters for the parametric sensor model
base: ../library/encounter_model_daa.yaml
seed: 101
set:
  daa.avoid: false  # the sensor is what is fitted: fly every encounter to its end
parts:
  - name: train
    set: {encounter_model.seed: 101}
    grid:
      encounter_model.sample: {start: 0, stop: 39, step: 1}
  - name: validate
    set: {encounter_model.seed: 202}
    grid:
      encounter_model.sample: {start: 0, stop: 19, step: 1}
