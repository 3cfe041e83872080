%YAML 1.2
---
name: !!str 0x1F
seed: !!int "17"
max_frames: 0012
output: {video: no, plots: Off, maps: FALSE, frames_png: n}
...
