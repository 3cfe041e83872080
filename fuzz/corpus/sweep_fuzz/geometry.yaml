# Monte Carlo over encounter geometry for a Boomerang-size (~2 m span) and a Cessna-size
# (11 m span) intruder: encounter angle, both speeds and both miss distances drawn per
# case, the whole engagement (39 s to the closest approach) so that the detection range is
# not cut short. Angles stay within +-40 deg, where a collision-course intruder stays
# inside the 51.4 deg field of view of the forward camera for these speeds.
#
# Default size: 2 parts x 8 = 16 cases of ~630 frames (about 80 s of one core).
# Full size: repetitions 100 (200 cases, ~16 core-minutes; use --workers, MPI or shards).
#
#   daasim sweep scenarios/studies/geometry.yaml --out out/geometry && daasim report out/geometry
name: geometry
description: Monte Carlo over encounter angle, speeds and miss distances, Boomerang and Cessna 172
base: ../library/engagement1_head_on.yaml
seed: 1248
repetitions: 8
random:
  engagement.encounter.encounter_angle_deg: {uniform: [-40, 40]}
  engagement.encounter.ownship_speed_mps: {uniform: [22, 30]}
  engagement.encounter.horizontal_miss_m: {normal: {mean: 0, sigma: 40}}
  engagement.encounter.vertical_miss_m: {uniform: [-30, 30]}
parts:
  - name: boomerang
    set:
      intruder.airframe: boomerang
      intruder.model: uav_boomerang
    random:
      engagement.encounter.intruder_speed_mps: {uniform: [20, 32]}
  - name: cessna172
    set:
      intruder.airframe: cessna172
      intruder.model: cessna172
    random:
      engagement.encounter.intruder_speed_mps: {uniform: [45, 60]}
