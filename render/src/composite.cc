#include "composite.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace daasim::render::internal {

void PsfKernel::Set(double sigma_px) {
  weights = {};
  radius_px = sigma_px > 0 ? std::min(kMaxRadiusPx, int(std::ceil(3 * sigma_px))) : 0;
  if (radius_px == 0) {
    weights[0] = 1;
    return;
  }
  const double s2 = sigma_px * sigma_px;
  double sum = 0;
  for (int j = -radius_px; j <= radius_px; ++j) sum += std::exp(-0.5 * j * j / s2);
  for (int j = 0; j <= radius_px; ++j) weights[j] = std::exp(-0.5 * j * j / s2) / sum;
}

void Compositor::Clear() {
  maps_.clear();
  a_.clear();
  b_.clear();
}

bool Compositor::Begin(const PixelRect& rect_px) {
  if (rect_px.empty()) return false;
  const size_t offset = a_.size();
  const size_t n = static_cast<size_t>(rect_px.width()) * rect_px.height();
  a_.resize(offset + n, 1.0f);
  b_.resize(offset + n, 0.0f);
  maps_.push_back({rect_px, offset});
  return true;
}

void Compositor::SetMesh(const MeshTile& tile, const PsfKernel& psf, const glm::dmat3* motion_H,
                         int motion_n) {
  const Map& map = maps_.back();
  const PixelRect& r = map.rect_px;
  const int rw = r.width();
  float* a = &a_[map.offset];
  float* b = &b_[map.offset];
  const int psf_r = psf.radius_px;
  const std::array<double, PsfKernel::kMaxRadiusPx + 1>& w = psf.weights;
  // The tile blurred by the separable PSF over the tile grown by its radius (e: extended).
  const int tw = tile.roi_px.width(), th = tile.roi_px.height();
  const int ex0 = tile.roi_px.x0 - psf_r, ey0 = tile.roi_px.y0 - psf_r;
  const int ew = tw + 2 * psf_r, eh = th + 2 * psf_r;
  blur_h_.assign(static_cast<size_t>(ew) * th * 2, 0.0);
  for (int y = 0; y < th; ++y)
    for (int x = 0; x < tw; ++x) {
      const float* src =
          &tile.pairs[(static_cast<size_t>(y) * tile.stride_px + tile.first_col + x) * 2];
      for (int i = -psf_r; i <= psf_r; ++i) {
        double* dst = &blur_h_[(static_cast<size_t>(y) * ew + x + psf_r + i) * 2];
        dst[0] += w[std::abs(i)] * src[0];
        dst[1] += w[std::abs(i)] * src[1];
      }
    }
  blur_.assign(static_cast<size_t>(ew) * eh * 2, 0.0);
  for (int y = 0; y < th; ++y)
    for (int j = -psf_r; j <= psf_r; ++j)
      for (int x = 0; x < ew; ++x) {
        const double* src = &blur_h_[(static_cast<size_t>(y) * ew + x) * 2];
        double* dst = &blur_[(static_cast<size_t>(y + psf_r + j) * ew + x) * 2];
        dst[0] += w[std::abs(j)] * src[0];
        dst[1] += w[std::abs(j)] * src[1];
      }
  // Adds the blurred (P, A) at image pixel (x, y); nothing outside the blurred tile.
  auto add_at = [&](int x, int y, double* pa) {
    const int bx = x - ex0, by = y - ey0;
    if (bx < 0 || by < 0 || bx >= ew || by >= eh) return;
    pa[0] += blur_[(static_cast<size_t>(by) * ew + bx) * 2];
    pa[1] += blur_[(static_cast<size_t>(by) * ew + bx) * 2 + 1];
  };
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) {
      double pa[2] = {0, 0};
      if (motion_n > 0) {
        for (int k = 0; k < motion_n; ++k) {
          const glm::dvec3 q = motion_H[k] * glm::dvec3(x, y, 1.0);
          add_at(int(std::floor(q.x / q.z + 0.5)), int(std::floor(q.y / q.z + 0.5)), pa);
        }
        pa[0] /= motion_n;
        pa[1] /= motion_n;
      } else {
        add_at(x, y, pa);
      }
      const size_t i = static_cast<size_t>(y - r.y0) * rw + (x - r.x0);
      a[i] = float(1.0 - pa[1]);
      b[i] = float(pa[0]);
    }
}

void Compositor::AddPoint(double energy, double sigma_px, const glm::vec2* path_px, int path_n) {
  const Map& map = maps_.back();
  const PixelRect& r = map.rect_px;
  float* b = &b_[map.offset];
  // ∫ over a pixel of a unit Gaussian = ¼·Δerf(x)·Δerf(y), erf argument (·)/(σ√2).
  const double kk = M_SQRT1_2 / sigma_px;
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) {
      double acc = 0;
      for (int j = 0; j < path_n; ++j) {
        const double dx = x - path_px[j].x, dy = y - path_px[j].y;
        acc += 0.25 * (std::erf((dx + 0.5) * kk) - std::erf((dx - 0.5) * kk)) *
               (std::erf((dy + 0.5) * kk) - std::erf((dy - 0.5) * kk));
      }
      b[static_cast<size_t>(y - r.y0) * r.width() + (x - r.x0)] += float(energy * acc / path_n);
    }
}

void Compositor::ApplyRow(int y, float* L) const {
  for (const Map& map : maps_) {
    const PixelRect& r = map.rect_px;
    if (y < r.y0 || y >= r.y1) continue;
    const int rw = r.width();
    const float* a = &a_[map.offset + static_cast<size_t>(y - r.y0) * rw];
    const float* b = &b_[map.offset + static_cast<size_t>(y - r.y0) * rw];
    for (int x = 0; x < rw; ++x) L[r.x0 + x] = a[x] * L[r.x0 + x] + b[x];
  }
}

}  // namespace daasim::render::internal
