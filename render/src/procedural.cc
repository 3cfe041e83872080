#include "procedural.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "daasim/core/rng.h"

namespace daasim::render::internal {
namespace {

// Periodic value noise on a lattice of `cells` per side (texture-periodic), sampled on
// the texture's own grid: texel x of an n-texel side sits at lattice coordinate
// x·cells/n. The lattice cell and smoothstep weight depend on x alone (and on y alone),
// so they are tabled once per axis instead of once per texel.
class ValueNoise {
 public:
  ValueNoise(int cells, int n, Rng& rng) : cells_(cells), v_(static_cast<size_t>(cells) * cells) {
    for (float& x : v_) x = static_cast<float>(rng.Uniform());
    const double scale = static_cast<double>(cells) / n;
    axis_.resize(static_cast<size_t>(n));
    for (int x = 0; x < n; ++x) {
      const double t = x * scale, ft = std::floor(t);
      const int i = static_cast<int>(ft);
      const double tt = t - ft;
      axis_[x] = {Wrap(i), Wrap(i + 1), tt * tt * (3 - 2 * tt)};
    }
  }
  float At(int x, int y) const {
    const Axis& ax = axis_[x];
    const Axis& ay = axis_[y];
    const float* row0 = &v_[static_cast<size_t>(ay.i0) * cells_];
    const float* row1 = &v_[static_cast<size_t>(ay.i1) * cells_];
    const double a = row0[ax.i0] + (row0[ax.i1] - row0[ax.i0]) * ax.s;
    const double b = row1[ax.i0] + (row1[ax.i1] - row1[ax.i0]) * ax.s;
    return static_cast<float>(a + (b - a) * ay.s);
  }

 private:
  struct Axis {
    int i0, i1;  // lattice indices either side, wrapped
    double s;    // smoothstep of the fraction
  };
  int Wrap(int i) const { return ((i % cells_) + cells_) % cells_; }
  int cells_;
  std::vector<float> v_;
  std::vector<Axis> axis_;
};

// Order-preserving unsigned key of a float: sign flipped for positives, all bits for
// negatives, so unsigned order is float order (except that −0 sorts just below +0).
uint32_t OrderKey(float f) {
  uint32_t bits;
  std::memcpy(&bits, &f, sizeof(bits));
  return bits & 0x80000000u ? ~bits : bits | 0x80000000u;
}

// Indices of v in ascending order of value: LSD radix sort, three 11-bit digits.
std::vector<uint32_t> AscendingOrder(const std::vector<float>& v) {
  const size_t n = v.size();
  std::vector<uint32_t> keys(n), order(n), keys_tmp(n), order_tmp(n);
  for (size_t i = 0; i < n; ++i) {
    keys[i] = OrderKey(v[i]);
    order[i] = static_cast<uint32_t>(i);
  }
  constexpr int kBits = 11, kBuckets = 1 << kBits;
  for (int shift = 0; shift < 32; shift += kBits) {
    std::vector<size_t> start(kBuckets + 1, 0);
    for (size_t i = 0; i < n; ++i) ++start[((keys[i] >> shift) & (kBuckets - 1)) + 1];
    for (int b = 0; b < kBuckets; ++b) start[b + 1] += start[b];
    for (size_t i = 0; i < n; ++i) {
      const size_t to = start[(keys[i] >> shift) & (kBuckets - 1)]++;
      keys_tmp[to] = keys[i];
      order_tmp[to] = order[i];
    }
    keys.swap(keys_tmp);
    order.swap(order_tmp);
  }
  return order;
}

// Maps values to their rank in [0,1] (histogram equalisation) and writes bytes. A
// value's rank is the number of values below it (ties share the lowest rank), read off
// one sort.
void Equalise(const std::vector<float>& v, std::vector<uint8_t>* out, int channel, int channels) {
  const size_t n = v.size();
  const std::vector<uint32_t> order = AscendingOrder(v);
  size_t rank = 0;
  for (size_t k = 0; k < n; ++k) {
    if (k == 0 || v[order[k]] != v[order[k - 1]]) rank = k;
    const double q = (rank + 0.5) / static_cast<double>(n);
    (*out)[static_cast<size_t>(order[k]) * channels + channel] =
        static_cast<uint8_t>(std::clamp(q * 256.0, 0.0, 255.0));
  }
}

}  // namespace

std::vector<uint8_t> MakeCloudTexture(uint64_t seed) {
  const int n = kCloudTexSize;
  Rng rng(Rng::DeriveSeed(seed, 0xc10d));
  constexpr int kOctaves = 5, kShadeOctaves = 3;
  std::vector<ValueNoise> dens, shade;
  for (int o = 0; o < kOctaves; ++o) dens.emplace_back(kCloudCells << o, n, rng);
  for (int o = 0; o < kShadeOctaves; ++o) shade.emplace_back((kCloudCells * 2) << o, n, rng);
  std::vector<float> d(static_cast<size_t>(n) * n), s(d.size());
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      double acc = 0, amp = 1;
      for (int o = 0; o < kOctaves; ++o) {
        acc += amp * dens[o].At(x, y);
        amp *= 0.5;
      }
      double acc2 = 0;
      amp = 1;
      for (int o = 0; o < kShadeOctaves; ++o) {
        acc2 += amp * shade[o].At(x, y);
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
