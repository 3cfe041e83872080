# Table III against the sun's position (sensitivity; Lai, Mejias & Ford 2011, §4.2). The
# paper gives neither the date, time nor headings of its flights, so where its sun stood is
# unknown, while each preset fixes one (engagements 1 and 3: azimuth 135°, elevation 45°;
# engagement 2: 300°, 40°). A matte aircraft against the sky is seen by its contrast: a
# visible side in shade is dark against the bright sky, a sunlit one nearly as bright as the
# sky. The right-angle intruder shows its flank, the head-on ones their fronts, so one sun
# favours one geometry over another. This study sweeps the sun's azimuth in even steps
# around the compass (each preset's elevation kept) for the three engagements of
# flight.yaml with the paper's compensation (image method): the report gives the ranges per
# azimuth and, in its first tables, pooled over all of them (the sun as an unknown).
# docs/validation.md, "Engagement 3 and the sun".
#
# Its seeds (master 2117) are not flight.yaml's, and nothing was fitted on either.
# Default size: 3 engagements x 8 azimuths x 3 runs = 72 cases, ~50 000 frames (about 15
# minutes on two cores).
#
#   daasim sweep scenarios/studies/flight_sun.yaml --out out/flight_sun && daasim report out/flight_sun
name: flight_sun
description: Table III against the sun's azimuth - engagements 1-3, extreme jitter compensated by the image method
seed: 2117
repetitions: 3
set:
  detector.algorithms: both
grid:
  scene.sun.azimuth_deg: [0, 45, 90, 135, 180, 225, 270, 315]
parts:
  - name: engagement1
    base: ../library/engagement1_flight.yaml
    paper:
      - source: Lai, Mejias & Ford (2011), Table III (compensated flight footage, engagement 1; its sun unknown)
        rows:
          - {hmm_detection_range_m: 412, viterbi_detection_range_m: 425}
  - name: engagement2
    base: ../library/engagement2_flight.yaml
    paper:
      - source: Lai, Mejias & Ford (2011), Table III (compensated flight footage, engagement 2; its sun unknown)
        rows:
          - {hmm_detection_range_m: 562, viterbi_detection_range_m: 564}
  - name: engagement3
    base: ../library/engagement3_flight.yaml
    paper:
      - source: Lai, Mejias & Ford (2011), Table III (compensated flight footage, engagement 3; its sun unknown)
        rows:
          - {hmm_detection_range_m: 881, viterbi_detection_range_m: 893}
