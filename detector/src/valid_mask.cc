#include "daasim/detector/valid_mask.h"

#include <algorithm>
#include <string>

#include "daasim/core/error.h"

namespace daasim::detector {
namespace {
std::string SizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }
}  // namespace

void RequireValidMask(const Image8& frame, const Image8& valid, const char* where) {
  DAASIM_REQUIRE(valid.SameSize(frame), where,
                 "mask " + SizeText(valid.width(), valid.height()) + " for frame " +
                     SizeText(frame.width(), frame.height()),
                 "valid mask must have the frame's size");
  const uint8_t* v = valid.data();
  DAASIM_REQUIRE(std::any_of(v, v + valid.size(), [](uint8_t x) { return x != 0; }), where,
                 "all pixels masked", "valid mask must keep at least one pixel");
}

}  // namespace daasim::detector
