#pragma once
// Rng: the one source of randomness, passed explicitly. Its own generator
// (xoshiro256**) and distributions, so the same seed gives the same bytes with any
// compiler or standard library (std::normal_distribution is implementation-defined).

#include <cstdint>

namespace daasim {

class Rng {
 public:
  explicit Rng(uint64_t seed = 0);

  // The seed of stream `index` of a master seed (sweep case i, a render layer ...):
  // independent-looking streams from (master, index) without storing state.
  static uint64_t DeriveSeed(uint64_t master, uint64_t index);

  uint64_t NextU64();
  double Uniform();                          // [0, 1)
  double Uniform(double lo, double hi);      // [lo, hi)
  int UniformInt(int lo, int hi_inclusive);  // lo..hi, unbiased
  double Normal();                           // N(0, 1), Marsaglia polar method
  double Normal(double mean, double sigma) { return mean + sigma * Normal(); }
  // Poisson(lambda), exact for small lambda, normal approximation above 64.
  int Poisson(double lambda);

 private:
  uint64_t s_[4];
  bool has_spare_ = false;
  double spare_ = 0;
};

}  // namespace daasim
