#include "daasim/eval/detection_window.h"

#include <algorithm>

#include "daasim/core/error.h"

namespace daasim::eval {

DetectionWindow::DetectionWindow(int frames) : w_(frames) {
  DAASIM_REQUIRE(frames >= 1, "consistent detection window", frames, "must be >= 1");
}

DetectionWindow::Events DetectionWindow::Add(const Frame& frame) {
  Events events;
  window_.push_back(frame);
  if (static_cast<int>(window_.size()) > w_) window_.pop_front();
  if (!consistent_ && static_cast<int>(window_.size()) == w_) {
    bool all_in_view = true;
    double min_target = std::numeric_limits<double>::infinity(), max_non_target = kNone;
    double delta_sum = 0;
    for (const Frame& f : window_) {
      all_in_view &= f.in_view;
      min_target = std::min(min_target, f.target);
      max_non_target = std::max(max_non_target, f.non_target);
      delta_sum += f.delta_dsnr_db;
    }
    if (all_in_view && min_target > max_non_target) {
      consistent_ = true;
      events.consistent = Consistent{min_target, max_non_target, delta_sum / w_};
    }
  }
  streak_ = frame.declared_on_target ? streak_ + 1 : 0;
  if (!operational_ && streak_ >= w_) {
    operational_ = true;
    events.operational = true;
  }
  return events;
}

}  // namespace daasim::eval
