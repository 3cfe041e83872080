#pragma once
// Close-minus-open (CMO) preprocessing, Lai, Mejias & Ford 2011 §3.1:
//   CMO_s(I) = closing(I, s) - opening(I, s), closing = erode(dilate), opening = dilate(erode)
//   Y = min(CMO_vertical(I), CMO_horizontal(I))
// with 1-D flat structuring elements of odd length (5 in the paper), centred, and
// replicated borders. close >= I >= open, so Y is in [0, 255] and fits 8 bits.

#include "daasim/core/image.h"

namespace daasim::detector {

struct CmoConfig {
  int length = 5;  // structuring-element length in pixels: odd, >= 3
  void Validate() const;
};

// Y = min(CMO_v, CMO_h) of `in` into `out` (resized to match; no allocation once sized).
void Cmo(const Image8& in, Image8* out, const CmoConfig& config = {});
Image8 Cmo(const Image8& in, const CmoConfig& config = {});

// Straightforward per-pixel reference (scalar, no tricks); the tests hold Cmo to it.
Image8 CmoReference(const Image8& in, const CmoConfig& config = {});

}  // namespace daasim::detector
