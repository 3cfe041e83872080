name: merge
scene:
  clouds:
    - &l {altitude_m: 800, coverage: 0.5}
    - <<: *l
      altitude_m: 1600
