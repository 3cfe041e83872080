# Table III the paper's way (Lai, Mejias & Ford 2011, §4.2): the three engagements with
# the raw footage's extreme jitter (band-limited small-UAV model, > 4 px/frame) and a
# compensation stage before detection. Per engagement, the methods side by side: none
# (raw extreme jitter into the detector), image (the paper's: Lucas-Kanade + template
# matching), gyro (the mount's BMI088-class gyro) and hybrid (gyro refined by image).
#
# The seeds (master 2013) are the reported set: nothing was tuned on them. The image
# method's consensus tolerance was set on the jitter-study scene (docs/stabilize.md), the
# likelihood table, read noise and thresholds on the scenes docs/metrics.md lists.
#
# Default size: 3 engagements x 4 methods x 3 runs = 36 cases, ~23 000 frames (about
# 4 minutes on two cores).
#
#   daasim sweep scenarios/studies/flight.yaml --out out/flight && daasim report out/flight
name: flight
description: Table III the paper's way - engagements 1-3, raw extreme jitter, compensation methods
seed: 2013
repetitions: 3
set:
  detector.algorithms: both
grid:
  stabilization.method: [none, image, gyro, hybrid]
parts:
  - name: engagement1
    base: ../library/engagement1_flight.yaml
    paper:
      - source: Lai, Mejias & Ford (2011), Table III (compensated flight footage, engagement 1)
        rows:
          - {stabilization.method: image, hmm_detection_range_m: 412,
             viterbi_detection_range_m: 425}
  - name: engagement2
    base: ../library/engagement2_flight.yaml
    paper:
      - source: Lai, Mejias & Ford (2011), Table III (compensated flight footage, engagement 2)
        rows:
          - {stabilization.method: image, hmm_detection_range_m: 562,
             viterbi_detection_range_m: 564}
  - name: engagement3
    base: ../library/engagement3_flight.yaml
    paper:
      - source: Lai, Mejias & Ford (2011), Table III (compensated flight footage, engagement 3)
        rows:
          - {stabilization.method: image, hmm_detection_range_m: 881,
             viterbi_detection_range_m: 893}
