# The closed loop on an encounter drawn from MIT Lincoln Laboratory's correlated encounter
# model (docs/airspace.md, docs/daa.md): two manned aircraft as the model describes them
# at the closest point of approach, the ownship carrying the paper's camera and detector.
# Each frame's declarations go to the tracker; a corrective alert (a confirmed track on a
# collision course) starts the avoidance manoeuvre after the pilot/autopilot delay; the
# same encounter is flown unequipped beside it. Outputs gain tracks.csv and the paired
# outcome in summary.json. Another encounter: encounter_model.sample.
#
#   daasim run scenarios/library/encounter_model_daa.yaml --out out/encounter --video
name: encounter_model_daa
description: A correlated-model encounter (MIT LL) with the detector, tracker and avoidance in the loop
intruder:
  airframe: cessna172
jitter:
  level: low
engagement:
  # The model's dynamics change once a second: a 20 ms step integrates them to well under
  # a metre over an encounter and costs half of the default 10 ms step's time.
  integration_step_s: 0.02
encounter_model:
  enabled: true
  seed: 2015
  sample: 6
  look_ahead_s: 30
  look_past_s: 10
  # Importance sampling towards small miss distances (hmd bins: < 500 ft, 500 ft - 0.5 NM,
  # 0.5 - 1 NM, 1 - 3 NM; vmd bins of 100 ft up to 900 ft, then 900 - 6000 ft); each
  # encounter carries its weight p/q into the risk ratio.
  hmd_bin_factors: [200, 10, 1, 1]
  vmd_bin_factors: [50, 20, 5, 2, 1, 1, 1, 1, 1, 1]
daa:
  enabled: true
scene:
  clouds:
    - {altitude_m: 1500, coverage: 0.3, contrast: 0.2}
