#pragma once
// Masks of valid pixels for the filters' masked steps (HmmBank, ViterbiFilter): an Image8
// of the frame's size, nonzero (255) where the pixel has source data, 0 where it has none
// (e.g. the border a stabilising warp leaves). A masked pixel is held at the filter's
// lowest state, so it is never the estimate, never the highest non-target value and
// passes nothing on to its neighbours.

#include "daasim/core/image.h"

namespace daasim::detector {

// Throws daasim::Error naming `where` unless `valid` has the frame's size and keeps at
// least one pixel (a frame with nothing valid has no estimate to give).
void RequireValidMask(const Image8& frame, const Image8& valid, const char* where);

}  // namespace daasim::detector
