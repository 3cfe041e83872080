#pragma once
// The target's apparent size in the CMO output around a declared position.

#include <optional>
#include <string_view>

#include "daasim/core/image.h"

namespace daasim::track {

struct ExtentConfig {
  int window_radius_px = 8;         // the blob must fit in (2r+1)² around the position
  int search_radius_px = 2;         // the local peak is sought this close to the position
  double threshold_fraction = 0.5;  // pixels >= fraction · peak belong to the blob
  double min_diameter_px = 2.0;     // below this the target is unresolved
  int min_peak = 1;                 // a peak below this (DN) is no target

  void Validate(std::string_view where = "ExtentConfig") const;
};

// The equivalent diameter (px) of the blob at (row, col). The blob: the 8-connected pixels
// >= threshold_fraction · peak around the window's local peak, grown by one pixel (its
// partly covered edge). D = 4 · det(C)^(1/4) from the blob's intensity-weighted second
// moments C (a uniform disc of diameter D has C = D²/16 · I). Edge pixels' centres lie
// outside their covered parts, which offsets a pixel's own 1/12 px² variance: discs of
// 2.5–3 px come out ≤ 0.35 px large, larger ones within 5 % (tests/track/extent_test). nullopt when
// unresolved (D < min_diameter_px), when the peak is below min_peak, or when the blob reaches the
// window's edge (larger than the window: not measurable here). CMO keeps features smaller than its
// structuring element, so blobs larger than that come out hollow or clipped. (row, col) outside the
// image throws daasim::Error.
std::optional<double> MeasureExtentPx(const Image8& cmo, int row, int col,
                                      const ExtentConfig& config);

}  // namespace daasim::track
