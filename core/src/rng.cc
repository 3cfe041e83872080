#include "daasim/core/rng.h"

#include <cmath>

namespace daasim {
namespace {
uint64_t SplitMix64(uint64_t& x) {
  uint64_t z = (x += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
}  // namespace

Rng::Rng(uint64_t seed) {
  uint64_t x = seed;
  for (auto& s : s_) s = SplitMix64(x);
}

uint64_t Rng::DeriveSeed(uint64_t master, uint64_t index) {
  uint64_t x = master ^ 0xD1B54A32D192ED03ull;
  uint64_t a = SplitMix64(x);
  x = a ^ (index * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull);
  return SplitMix64(x);
}

uint64_t Rng::NextU64() {
  const uint64_t result = Rotl(s_[1] * 5, 7) * 9;
  const uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = Rotl(s_[3], 45);
  return result;
}

double Rng::Uniform() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }

double Rng::Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

int Rng::UniformInt(int lo, int hi_inclusive) {
  const uint64_t span = static_cast<uint64_t>(static_cast<int64_t>(hi_inclusive) - lo) + 1;
  const uint64_t limit = UINT64_MAX - UINT64_MAX % span;
  uint64_t r;
  do r = NextU64();
  while (r >= limit);
  return static_cast<int>(lo + static_cast<int64_t>(r % span));
}

double Rng::Normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u, v, s;
  do {
    u = 2.0 * Uniform() - 1.0;
    v = 2.0 * Uniform() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double m = std::sqrt(-2.0 * std::log(s) / s);
  spare_ = v * m;
  has_spare_ = true;
  return u * m;
}

int Rng::Poisson(double lambda) {
  if (lambda <= 0) return 0;
  if (lambda > 64) {
    const double x = std::round(Normal(lambda, std::sqrt(lambda)));
    return x < 0 ? 0 : static_cast<int>(x);
  }
  const double l = std::exp(-lambda);
  int k = 0;
  double p = Uniform();
  while (p > l) {
    ++k;
    p *= Uniform();
  }
  return k;
}

}  // namespace daasim
