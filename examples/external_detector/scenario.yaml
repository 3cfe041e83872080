# The paper's engagement 1 (head-on, 51 m/s closing, moderate jitter) with the example
# external detector (cmo_detector.py: OpenCV close-minus-open and the frame's maximum)
# beside the HMM filter bank and the Viterbi filter; docs/external_detector.md.
#   daasim run examples/external_detector/scenario.yaml --out out/external_cmo
name: external_cmo
description: Paper engagement 1 with an external Python/OpenCV CMO detector beside hmm and viterbi
engagement_preset: paper1_head_on
jitter:
  level: moderate
detector:
  algorithms: all
  external:
    # Debian's python3 has cv2 and numpy (scripts/setup); the script resolves against
    # this folder.
    command: [/usr/bin/python3, cmo_detector.py, --threshold, "20"]
    input: frame
    timeout_s: 5
    threshold: 20
