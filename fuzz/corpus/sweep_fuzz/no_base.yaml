set: {max_frames: 5}
grid:
  detector.algorithms: [hmm, viterbi]
