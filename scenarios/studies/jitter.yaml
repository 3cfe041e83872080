# The paper's jitter study (Lai, Mejias & Ford 2011, §4.1, Tables I-II), with the detector
# in the loop: a large, distinct target (~8 px, ~270 m ahead, 1 m/s closing) under camera
# jitter, both algorithms (HMM filter bank and Viterbi), repeated with fresh seeds so that
# `daasim report` can give confidence intervals.
#
#   part "levels":    the paper's bands low (0-1), moderate (1-3), extreme (4-8 px/frame)
#   part "magnitude": a finer sweep, custom jitter of exactly m px/frame, m = 0, 1, ... 8
#   part "stabilization": each level again with a compensation stage before detection
#                     (none, image, phase, gyro, hybrid; docs/stabilize.md): the residual
#                     motion, tracking and ΔDSNR per method, and whether the rule of thumb
#                     still predicts tracking after compensation
#
# Default size (about a minute on two cores): 3 x 4 + 9 x 2 + 3 x 5 x 2 = 60 cases of
# 150 frames.
# Full size (the numbers in docs/scaling.md): repetitions 20 and 10, max_frames 0 (the
# whole 20 s, 300 frames): 150 cases, 45 000 frames, about 6-7 minutes of one core
# (the rate measured on 2026-12-15).
#
#   daasim sweep scenarios/studies/jitter.yaml --out out/jitter && daasim report out/jitter
name: jitter
description: The paper's jitter study, levels low to extreme and magnitude 0-8 px/frame
base: ../library/jitter_study_low.yaml
seed: 2011
set:
  max_frames: 150
  detector.algorithms: both
parts:
  - name: levels
    repetitions: 4
    grid:
      jitter.level: [low, moderate, extreme]
    # The paper's figures, shown beside ours by `daasim report`. Its outcome is per
    # tracking period; ours per run (tracked in >= 50% of the in-view frames), so its
    # moderate-jitter HMM periods stand beside our successful and failed runs.
    paper:
      - source: Lai, Mejias & Ford (2011), Table I (HMM filter bank, 5x5 patch)
        rows:
          - {jitter.level: low, outcome: success,
             hmm_mean_tdsnr_db: 72.84, hmm_mean_fdsnr_db: 40.71, hmm_mean_delta_dsnr_db: 32.13}
          - {jitter.level: moderate, outcome: success, note: success periods,
             hmm_mean_tdsnr_db: 71.12, hmm_mean_fdsnr_db: 40.93, hmm_mean_delta_dsnr_db: 30.19}
          - {jitter.level: moderate, outcome: failure, note: fail periods,
             hmm_mean_tdsnr_db: -58.61, hmm_mean_fdsnr_db: 38.10, hmm_mean_delta_dsnr_db: -96.71}
          - {jitter.level: extreme, outcome: failure,
             hmm_mean_tdsnr_db: -57.60, hmm_mean_fdsnr_db: 35.61, hmm_mean_delta_dsnr_db: -93.21}
      - source: Lai, Mejias & Ford (2011), Table II (Viterbi-based filter)
        rows:
          - {jitter.level: low, outcome: success, viterbi_mean_tdsnr_db: 36.20,
             viterbi_mean_fdsnr_db: 33.28, viterbi_mean_delta_dsnr_db: 2.92}
          - {jitter.level: moderate, outcome: success, viterbi_mean_tdsnr_db: 35.33,
             viterbi_mean_fdsnr_db: 32.30, viterbi_mean_delta_dsnr_db: 3.03}
          - {jitter.level: extreme, outcome: failure, viterbi_mean_tdsnr_db: 30.00,
             viterbi_mean_fdsnr_db: 29.60, viterbi_mean_delta_dsnr_db: 0.40}
  - name: magnitude
    repetitions: 2
    set:
      jitter.level: custom
    grid:
      jitter.max_px: {start: 0, stop: 8, step: 1}
    link:
      jitter.min_px: jitter.max_px
  - name: stabilization
    repetitions: 2
    grid:
      jitter.level: [low, moderate, extreme]
      stabilization.method: [none, image, phase, gyro, hybrid]
