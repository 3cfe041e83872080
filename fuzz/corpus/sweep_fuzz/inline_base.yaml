name: inline
base: {name: x, max_frames: 10, jitter: {level: custom}, scene: {clouds: [{coverage: 0.3}]}}
repetitions: 2
grid:
  jitter.max_px: [1, 3]
  scene.clouds[0].coverage: {start: 0.1, stop: 0.5, step: 0.2}
random:
  engagement.encounter.intruder_speed_mps: {uniform: [20, 30]}
  scene.atmosphere.visibility_km: {log_uniform: [5, 50]}
  engagement.encounter.vertical_miss_m: {normal: {mean: 0, sigma: 20}}
  intruder.airframe: {choice: [boomerang, cessna172]}
link: {jitter.min_px: jitter.max_px}
