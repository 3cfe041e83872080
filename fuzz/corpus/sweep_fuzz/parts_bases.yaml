name: parts
seed: 7
parts:
  - name: a
    base: ../library/cloudy.yaml
    grid: {jitter.level: [extreme]}
  - name: b
    base: ../library/hazy_5km.yaml
    repetitions: 3
    set: {jitter.level: custom, jitter.max_px: 2}
    link: {jitter.min_px: jitter.max_px}
