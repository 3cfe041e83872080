#pragma once
// The paper's two detection rules over successive frames (Lai, Mejias & Ford 2011 §4),
// in one place for both scorers: RunScorer (a filter's output maps) and ScoreDetections
// (anyone's detections, `daasim score`).
//  - Consistent detection: the first window of W successive frames, all with the target
//    in view, in which min(target value) > max(non-target value), i.e. a threshold exists
//    that detects the target in all W frames with zero false alarms. Dated at the
//    window's last frame: the moment the decision is available.
//  - Operational detection: the first frame ending W successive frames declared on the
//    target at the operational threshold.

#include <deque>
#include <limits>
#include <optional>

namespace daasim::eval {

class DetectionWindow {
 public:
  static constexpr double kNone = -std::numeric_limits<double>::infinity();
  struct Frame {
    double target = kNone;      // the best value on the target (kNone: nothing there)
    double non_target = kNone;  // the best value elsewhere (kNone: nothing there)
    bool in_view = false;
    bool declared_on_target = false;
    double delta_dsnr_db = 0;  // averaged over the consistent window
  };
  // The window that made the consistent detection: any threshold in
  // [max_non_target, min_target) detects the target in all its frames, no false alarm.
  struct Consistent {
    double min_target = 0, max_non_target = 0, mean_delta_dsnr_db = 0;
  };
  struct Events {
    std::optional<Consistent> consistent;  // this frame completes the first consistent window
    bool operational = false;              // this frame is the first operational detection
  };

  explicit DetectionWindow(int frames);  // W >= 1
  Events Add(const Frame& frame);

 private:
  int w_;
  std::deque<Frame> window_;
  bool consistent_ = false, operational_ = false;
  int streak_ = 0;
};

}  // namespace daasim::eval
