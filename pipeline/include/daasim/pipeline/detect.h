#pragma once
// The detector alone on footage (`daasim detect`): frames from a FrameSource → CMO →
// DetectorSet → detections.csv (and maps). Decoding and CMO run up to four frames ahead
// on a thread of their own, and with DetectorSetConfig::concurrent each detector steps
// through the frames on its own thread at its own pace (no per-frame barrier), so on two
// cores the loop costs about its total work over two. Every mode writes the same bytes.

#include <string>
#include <vector>

#include "daasim/detector/cmo.h"
#include "daasim/detector/likelihood.h"
#include "daasim/pipeline/detector_set.h"
#include "daasim/pipeline/frame_source.h"
#include "daasim/pipeline/synthetic_sequence.h"
#include "daasim/stabilize/stabilizer.h"

namespace daasim::pipeline {

struct DetectOptions {
  DetectorSetConfig detectors;
  detector::CmoConfig cmo;
  // Between decode and CMO. Footage has no gyro: image, phase or none. Declarations are
  // still reported in the input frames' pixels, and motion.csv has each frame's estimate.
  stabilize::StabilizerConfig stabilization;
  std::string out_dir = "out/detect";  // detections.csv (+ truth.csv, maps/)
  bool force = false;       // replace out_dir even if it holds files daasim did not write
  bool write_maps = false;  // maps/{cmo,<detector>}_NNNNNN.tiff
  bool quiet = false;       // no progress bar
  // Decode and CMO ahead of the filters on a second thread. Without it, and without
  // detectors.concurrent, everything runs on the calling thread.
  bool overlap_decode = true;
};

struct DetectAlgorithmStats {
  std::string name;
  double threshold = 0;
  int declared_frames = 0;
  int first_declared = -1;
  double max_statistic = -1e300;
  int tracked_frames = 0;  // synthetic input only: estimate within 2 px of the truth
  double filter_s = 0;     // this filter's own time, summed over frames
};

// Seconds summed over frames per stage; wall_s is the whole loop. filters_s counts, per
// frame, the slowest detector thread (the sum of the detectors on one thread).
struct DetectProfile {
  double decode_s = 0, stabilize_s = 0, cmo_s = 0, filters_s = 0, write_s = 0, wall_s = 0;
};

struct DetectResult {
  int frames = 0, width = 0, height = 0;
  int frames_without_motion_estimate = 0;        // with a stabilisation method, frames 1..n-1
  std::vector<DetectAlgorithmStats> algorithms;  // DetectorSet order
  DetectProfile profile;
  bool interrupted = false;  // nothing was written then
  std::string out_dir;       // the committed folder
};

// Runs the detectors over every frame of `source`. `synthetic` (may be null) is the same
// object as `source` when the input is the built-in sequence: its truth is written and
// tracking counted. Throws daasim::Error for a frame that cannot be decoded.
DetectResult DetectFootage(FrameSource* source, const SyntheticSequence* synthetic,
                           const detector::LikelihoodTable& table, const DetectOptions& options);

}  // namespace daasim::pipeline
