# The opt-in scene models together: procedural land cover (fields, woods, water, villages,
# roads), the analytic clear sky with the sun's disc, and sunlit cumulus; the intruder
# slightly below the horizon so that it crosses both sky and land.
name: farmland_sunlit
description: Head-on over farmland, analytic sky and sun, sunlit cumulus, glinting intruder
engagement:
  encounter:
    encounter_angle_deg: 0
    ownship_speed_mps: 26
    intruder_speed_mps: 25
    horizontal_miss_m: 20
    vertical_miss_m: -30
    time_to_cpa_s: 40
  duration_s: 42
jitter:
  level: low
camera:
  mount: {pitch_deg: -4}
scene:
  sun: {azimuth_deg: 20, elevation_deg: 25}
  sky: {model: analytic, turbidity: 3}
  terrain: {style: landcover}
  clouds:
    - {style: cumulus, altitude_m: 1400, coverage: 0.3, softness: 0.03, feature_size_m: 600}
  atmosphere: {visibility_km: 25}
  aircraft: {specular: 0.6, shininess: 40}
