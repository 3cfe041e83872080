// libFuzzer target: a detections CSV (frame,x,y,score; `daasim score --detections`) through
// eval::ParseDetectionsCsv against a fixed truth of 40 frames, then scored.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "daasim/eval/external_score.h"
#include "fuzz_util.h"

namespace {
std::vector<daasim::eval::TruthSample> Truth() {
  std::vector<daasim::eval::TruthSample> t(40);
  for (int k = 0; k < 40; ++k) {
    t[k].frame = 2 * k;  // exported every 2nd frame
    t[k].t_s = k / 7.5;
    t[k].in_view = k >= 5;
    t[k].centre = {100.0 + k, 80.0 - 0.5 * k};
    t[k].half_extent_px = 1.5;
    t[k].range_m = 2000.0 - 40.0 * k;
    t[k].time_to_impact_s = 39.0 - k;
  }
  return t;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace daasim;
  static const std::vector<eval::TruthSample> truth = Truth();
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::optional<eval::DetectionsTable> table;
  if (!fuzz::LoadsOrRejects([&] { table = eval::ParseDetectionsCsv(text, "fuzz.csv", truth, 2); }))
    return 0;
  fuzz::MustSucceed("ScoreDetections",
                    [&] { eval::ScoreDetections(truth, table->per_frame, 7.5, {}); });
  return 0;
}
