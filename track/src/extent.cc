#include "daasim/track/extent.h"

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <vector>

#include "validate.h"

namespace daasim::track {

void ExtentConfig::Validate(std::string_view where) const {
  using internal::RequireRange;
  RequireRange(where, "window_radius_px", window_radius_px, 1, 256);
  RequireRange(where, "search_radius_px", search_radius_px, 0, window_radius_px - 1);
  DAASIM_REQUIRE(
      std::isfinite(threshold_fraction) && threshold_fraction > 0 && threshold_fraction <= 1,
      internal::Field(where, "threshold_fraction"), threshold_fraction, "must be in (0, 1]");
  RequireRange(where, "min_diameter_px", min_diameter_px, 0.0, 2.0 * window_radius_px);
  RequireRange(where, "min_peak", min_peak, 1, 255);
}

std::optional<double> MeasureExtentPx(const Image8& cmo, int row, int col,
                                      const ExtentConfig& config) {
  config.Validate();
  DAASIM_REQUIRE(row >= 0 && row < cmo.height() && col >= 0 && col < cmo.width(), "MeasureExtentPx",
                 ToText(row) + ", " + ToText(col),
                 "position must lie inside the " + ToText(cmo.width()) + "x" +
                     ToText(cmo.height()) + " image");
  // The local peak near the declared position.
  const int s = config.search_radius_px;
  int pr = row, pc = col, peak = -1;
  for (int r = std::max(0, row - s); r <= std::min(cmo.height() - 1, row + s); ++r) {
    for (int c = std::max(0, col - s); c <= std::min(cmo.width() - 1, col + s); ++c) {
      if (cmo.at(r, c) > peak) {
        peak = cmo.at(r, c);
        pr = r;
        pc = c;
      }
    }
  }
  if (peak < config.min_peak) return std::nullopt;
  const double threshold = std::max(1.0, config.threshold_fraction * peak);

  // 8-connected flood fill from the peak, inside the window around the position.
  const int w = config.window_radius_px;
  const int r0 = row - w, c0 = col - w, side = 2 * w + 1;
  std::vector<char> seen(static_cast<size_t>(side) * side, 0);
  std::vector<std::pair<int, int>> stack{{pr, pc}};
  seen[static_cast<size_t>(pr - r0) * side + (pc - c0)] = 1;
  while (!stack.empty()) {
    const auto [r, c] = stack.back();
    stack.pop_back();
    // A blob that reaches the window's edge (or the image's) is larger than can be measured.
    if (r == r0 || r == r0 + side - 1 || c == c0 || c == c0 + side - 1 || r == 0 || c == 0 ||
        r == cmo.height() - 1 || c == cmo.width() - 1) {
      return std::nullopt;
    }
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        const int rr = r + dr, cc = c + dc;
        char& v = seen[static_cast<size_t>(rr - r0) * side + (cc - c0)];
        if (v || cmo.at(rr, cc) < threshold) continue;
        v = 1;
        stack.push_back({rr, cc});
      }
    }
  }
  // Intensity-weighted moments over the blob grown by one pixel: its edge pixels, below
  // the threshold, carry the partial coverage that a binary mask would round away.
  double n = 0, sr = 0, sc = 0, srr = 0, scc = 0, src = 0;
  for (int r = r0 + 1; r < r0 + side - 1; ++r) {
    for (int c = c0 + 1; c < c0 + side - 1; ++c) {
      if (r < 0 || c < 0 || r >= cmo.height() || c >= cmo.width()) continue;
      bool near = false;
      for (int dr = -1; dr <= 1 && !near; ++dr)
        for (int dc = -1; dc <= 1 && !near; ++dc)
          near = seen[static_cast<size_t>(r + dr - r0) * side + (c + dc - c0)];
      if (!near) continue;
      const double w = cmo.at(r, c);
      n += w;
      sr += w * r;
      sc += w * c;
      srr += w * r * r;
      scc += w * c * c;
      src += w * r * c;
    }
  }
  const double mr = sr / n, mc = sc / n;
  Eigen::Matrix2d C;
  C << srr / n - mr * mr, src / n - mr * mc, src / n - mr * mc, scc / n - mc * mc;
  const double d = 4.0 * std::pow(std::max(0.0, C.determinant()), 0.25);
  if (d < config.min_diameter_px) return std::nullopt;
  return d;
}

}  // namespace daasim::track
