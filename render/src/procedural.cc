#include "procedural.h"

#include <algorithm>
#include <cmath>

#include "daasim/core/rng.h"

namespace daasim::render::internal {
namespace {

// Periodic value noise on a lattice of `cells` per side (texture-periodic).
class ValueNoise {
 public:
  ValueNoise(int cells, Rng& rng) : cells_(cells), v_(static_cast<size_t>(cells) * cells) {
    for (float& x : v_) x = static_cast<float>(rng.Uniform());
  }
  // x, y in lattice units.
  float At(double x, double y) const {
    const double fx = std::floor(x), fy = std::floor(y);
    const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
    const double tx = x - fx, ty = y - fy;
    const double sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
    auto g = [&](int i, int j) {
      i = ((i % cells_) + cells_) % cells_;
      j = ((j % cells_) + cells_) % cells_;
      return v_[static_cast<size_t>(j) * cells_ + i];
    };
    const double a = g(ix, iy) + (g(ix + 1, iy) - g(ix, iy)) * sx;
    const double b = g(ix, iy + 1) + (g(ix + 1, iy + 1) - g(ix, iy + 1)) * sx;
    return static_cast<float>(a + (b - a) * sy);
  }

 private:
  int cells_;
  std::vector<float> v_;
};

// Maps values to their rank in [0,1] (histogram equalisation) and writes bytes.
void Equalise(const std::vector<float>& v, std::vector<uint8_t>* out, int channel, int channels) {
  std::vector<float> sorted = v;
  std::sort(sorted.begin(), sorted.end());
  const size_t n = v.size();
  for (size_t i = 0; i < n; ++i) {
    const size_t rank = std::lower_bound(sorted.begin(), sorted.end(), v[i]) - sorted.begin();
    const double q = (rank + 0.5) / static_cast<double>(n);
    (*out)[i * channels + channel] = static_cast<uint8_t>(std::clamp(q * 256.0, 0.0, 255.0));
  }
}

}  // namespace

std::vector<uint8_t> MakeCloudTexture(uint64_t seed) {
  const int n = kCloudTexSize;
  Rng rng(Rng::DeriveSeed(seed, 0xc10d));
  constexpr int kOctaves = 5;
  std::vector<ValueNoise> dens, shade;
  for (int o = 0; o < kOctaves; ++o) dens.emplace_back(kCloudCells << o, rng);
  for (int o = 0; o < 3; ++o) shade.emplace_back((kCloudCells * 2) << o, rng);
  std::vector<float> d(static_cast<size_t>(n) * n), s(d.size());
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      double acc = 0, amp = 1;
      for (int o = 0; o < kOctaves; ++o) {
        const double scale = static_cast<double>(kCloudCells << o) / n;
        acc += amp * dens[o].At(x * scale, y * scale);
        amp *= 0.5;
      }
      double acc2 = 0;
      amp = 1;
      for (int o = 0; o < 3; ++o) {
        const double scale = static_cast<double>((kCloudCells * 2) << o) / n;
        acc2 += amp * shade[o].At(x * scale, y * scale);
        amp *= 0.5;
      }
      d[static_cast<size_t>(y) * n + x] = static_cast<float>(acc);
      s[static_cast<size_t>(y) * n + x] = static_cast<float>(acc2);
    }
  }
  std::vector<uint8_t> tex(static_cast<size_t>(n) * n * 2);
  Equalise(d, &tex, 0, 2);
  Equalise(s, &tex, 1, 2);
  return tex;
}

}  // namespace daasim::render::internal
