name: [not, a, scalar]
seed: -3
max_frames: 1e400
jitter: {level: sideways, min_px: .nan, max_px: .inf}
detector: {cmo: {length: 4.5}, hmm_threshold: "2"}
unknown_key: 1
