#include "daasim/detector/hmm_bank.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <vector>

#include "daasim/core/error.h"
#include "daasim/core/rng.h"
#include "daasim/detector/cmo.h"
#include "daasim/detector/likelihood.h"

namespace daasim::detector {
namespace {

// The synthetic sensor of these tests: flat grey 100 DN, white Gaussian noise of
// kNoiseSigma DN, and optionally a point target with a Gaussian PSF (sigma 0.7 px) whose
// peak is snr * kNoiseSigma above the background. Frames go through the real CMO.
constexpr double kNoiseSigma = 2.0;

Image8 SensorFrame(int w, int h, Rng& rng, double target_row = -1, double target_col = -1,
                   double snr = 0) {
  std::vector<double> v(static_cast<size_t>(w) * h, 100.0);
  if (snr > 0) {
    const double amp = snr * kNoiseSigma, s2 = 2 * 0.7 * 0.7;
    const int r0 = static_cast<int>(std::lround(target_row));
    const int c0 = static_cast<int>(std::lround(target_col));
    for (int r = std::max(0, r0 - 3); r <= std::min(h - 1, r0 + 3); ++r) {
      for (int c = std::max(0, c0 - 3); c <= std::min(w - 1, c0 + 3); ++c) {
        const double d2 = (r - target_row) * (r - target_row) + (c - target_col) * (c - target_col);
        v[static_cast<size_t>(r) * w + c] += amp * std::exp(-d2 / s2);
      }
    }
  }
  Image8 im(w, h);
  for (size_t i = 0; i < im.size(); ++i) {
    const double x = std::round(v[i] + rng.Normal(0, kNoiseSigma));
    im.data()[i] = static_cast<uint8_t>(std::clamp(x, 0.0, 255.0));
  }
  return im;
}

Image8 CmoFrame(int w, int h, Rng& rng, double tr = -1, double tc = -1, double snr = 0) {
  return Cmo(SensorFrame(w, h, rng, tr, tc, snr));
}

// The paper's recipe (§3.2.1): train the two histograms on >= 100 frames of the sensor,
// target pixel = the pixel nearest the target centre. SNR 3..6 so that the table covers
// the targets the tests use.
const LikelihoodTable& TrainedTable() {
  static const LikelihoodTable table = [] {
    Rng rng(1234);
    LikelihoodTrainer trainer;
    const int w = 96, h = 64;
    for (int k = 0; k < 120; ++k) {
      const double tr = rng.Uniform(5, h - 5), tc = rng.Uniform(5, w - 5);
      const double snr = rng.Uniform(3, 6);
      Image8 mask(w, h, 0);
      mask.at(static_cast<int>(std::lround(tr)), static_cast<int>(std::lround(tc))) = 1;
      trainer.Add(CmoFrame(w, h, rng, tr, tc, snr), mask);
    }
    return trainer.Build();
  }();
  return table;
}

double Sum(const ImageF& im) {
  double s = 0;
  for (size_t i = 0; i < im.size(); ++i) s += im.data()[i];
  return s;
}

// Finite and at least `lowest` everywhere (lowest > FLT_MIN keeps denormals out).
bool AllFiniteAtLeast(const ImageF& im, float lowest) {
  for (size_t i = 0; i < im.size(); ++i) {
    if (!std::isfinite(im.data()[i]) || !(im.data()[i] >= lowest)) return false;
  }
  return true;
}

double Distance(int row, int col, double tr, double tc) { return std::hypot(row - tr, col - tc); }

// ---------------------------------------------------------------------------------------

TEST(HmmConfigTest, ValidateNamesTheField) {
  auto expect_field = [](HmmConfig c, const std::string& field) {
    try {
      c.Validate();
      FAIL() << field << " accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.where(), "HmmConfig." + field);
    }
  };
  HmmConfig c;
  EXPECT_NO_THROW(c.Validate());
  c = {};
  c.patch_radius = 0;
  expect_field(c, "patch_radius");
  c = {};
  c.patch_radius = 4;
  expect_field(c, "patch_radius");
  c = {};
  c.patch_bias_px = 2.5;
  expect_field(c, "patch_bias_px");
  c = {};
  c.patch_bias_px = -0.5;  // below the schema's lower bound too: one range
  expect_field(c, "patch_bias_px");
  c = {};
  c.patch_sigma_px = -1;
  expect_field(c, "patch_sigma_px");
  c = {};
  c.ewma_length = 0.5;
  expect_field(c, "ewma_length");
  c = {};
  c.ewma_length = NAN;
  expect_field(c, "ewma_length");
  c = {};
  c.eta0 = INFINITY;
  expect_field(c, "eta0");
  c = {};
  c.floor_relative = 0;
  expect_field(c, "floor_relative");
  c = {};
  c.num_threads = 0;
  expect_field(c, "num_threads");
  EXPECT_THROW(HmmBank bank(c), Error);
}

TEST(HmmPatchTest, QuadrantPatchesAreNormalisedAndPointTheirWay) {
  for (int radius = 1; radius <= 3; ++radius) {
    HmmConfig config;
    config.patch_radius = radius;
    for (int f = 0; f < kHmmNumFilters; ++f) {
      const HmmPatch p = QuadrantPatch(config, f);
      double total = 0, mean_dr = 0, mean_dc = 0;
      for (int dr = -radius; dr <= radius; ++dr) {
        for (int dc = -radius; dc <= radius; ++dc) {
          total += p.at(dr, dc);
          mean_dr += dr * p.at(dr, dc);
          mean_dc += dc * p.at(dr, dc);
          EXPECT_GT(p.at(dr, dc), 0);
        }
      }
      EXPECT_NEAR(total, 1.0, 1e-12);
      // A real self-transition, likelier than a step against the quadrant.
      const int sr = (f & 2) ? 1 : -1, sc = (f & 1) ? 1 : -1;
      EXPECT_GE(p.at(0, 0), 0.05);
      EXPECT_GT(p.at(0, 0), 2 * p.at(-sr, -sc));
      EXPECT_GT(p.at(sr, sc), p.at(0, 0));
      // Filter index = 2·down + right: the mean motion has the quadrant's signs.
      EXPECT_GT((f & 2) ? mean_dr : -mean_dr, 0.3) << radius << " " << f;
      EXPECT_GT((f & 1) ? mean_dc : -mean_dc, 0.3) << radius << " " << f;
    }
  }
  // The documented 5x5 kernel.
  const std::vector<double> k = HmmConfig{}.ForwardKernel();
  ASSERT_EQ(k.size(), 5u);
  EXPECT_NEAR(k[0], 0.0094, 1e-4);
  EXPECT_NEAR(k[1], 0.0894, 1e-4);
  EXPECT_NEAR(k[2], 0.3117, 1e-4);
  EXPECT_NEAR(k[3], 0.4003, 1e-4);
  EXPECT_NEAR(k[4], 0.1891, 1e-4);
}

TEST(HmmBankTest, PosteriorSumsToOneEveryFrame) {
  // Tolerance: float state, sum taken in double: |Σ x̂ − 1| <= 1e-5.
  for (int threads : {1, 2}) {
    HmmConfig config;
    config.num_threads = threads;
    HmmBank bank(config, TrainedTable());
    Rng rng(5);
    for (int k = 0; k < 60; ++k) {
      bank.Step(CmoFrame(64, 48, rng, 20 + 0.5 * k, 10 + 0.5 * k, k < 30 ? 5 : 0));
      for (int f = 0; f < kHmmNumFilters; ++f) {
        ASSERT_NEAR(Sum(bank.posterior(f)), 1.0, 1e-5) << "frame " << k << " filter " << f;
        // The unnormalised view and its mass give the same x̂ (as eval scores it).
        const double mass = bank.posterior_mass(f);
        ASSERT_NEAR(Sum(bank.posterior_unnormalised(f)) / mass, 1.0, 1e-5);
        const ImageF& x = bank.posterior(f);
        for (size_t n = 0; n < x.size(); n += 97) {
          ASSERT_NEAR(bank.posterior_unnormalised(f).data()[n] / mass, x.data()[n],
                      1e-6 * x.data()[n] + 1e-30);
        }
        // The sweep's per-row sums (float, tolerance 1e-5 relative) and maxima (exact).
        const ImageF& alpha = bank.posterior_unnormalised(f);
        ASSERT_EQ(bank.posterior_row_sums(f).size(), static_cast<size_t>(alpha.height()));
        for (int r = 0; r < alpha.height(); ++r) {
          double sum = 0;
          float max = 0;
          for (int c = 0; c < alpha.width(); ++c) {
            sum += alpha.at(r, c);
            max = std::max(max, alpha.at(r, c));
          }
          ASSERT_NEAR(bank.posterior_row_sums(f)[r], sum, 1e-5 * sum);
          ASSERT_EQ(bank.posterior_row_maxima(f)[r], max);
        }
      }
    }
  }
}

// The vectorised bank against the double-precision, general-patch reference. Stated
// tolerance: per pixel |x̂ − x̂_ref| <= 2e-5 · max(x̂_ref) + 1e-12; |η − η_ref| <= 1e-4.
TEST(HmmBankTest, MatchesScalarReference) {
  struct Case {
    int w, h, radius, threads;
  };
  const Case cases[] = {{1, 1, 2, 1},   {5, 3, 2, 1},   {37, 23, 1, 1},
                        {37, 23, 2, 1}, {37, 23, 3, 1}, {2, 40, 3, 2},
                        {61, 40, 2, 2}, {33, 70, 1, 2}, {19, 17, 3, 1}};
  for (const Case& cs : cases) {
    HmmConfig config;
    config.patch_radius = cs.radius;
    config.num_threads = cs.threads;
    HmmBank bank(config, TrainedTable());
    HmmBankReference ref(config, TrainedTable());
    Rng rng(99 + cs.w * 7 + cs.h);
    for (int k = 0; k < 25; ++k) {
      const Image8 y =
          CmoFrame(cs.w, cs.h, rng, cs.h / 2.0 + 0.3 * k, cs.w / 3.0 + 0.4 * k, k % 7 == 3 ? 0 : 4);
      const HmmOutput& a = bank.Step(y);
      const HmmOutput& b = ref.Step(y);
      for (int f = 0; f < kHmmNumFilters; ++f) {
        const ImageF& p = bank.posterior(f);
        const ImageT<double>& q = ref.posterior(f);
        double qmax = 0, worst = 0;
        for (size_t i = 0; i < q.size(); ++i) qmax = std::max(qmax, q.data()[i]);
        for (size_t i = 0; i < q.size(); ++i) {
          worst = std::max(worst, std::abs(p.data()[i] - q.data()[i]));
        }
        ASSERT_LE(worst, 2e-5 * qmax + 1e-12) << cs.w << "x" << cs.h << " R" << cs.radius << " T"
                                              << cs.threads << " frame " << k << " filter " << f;
        ASSERT_NEAR(a.filters[f].eta, b.filters[f].eta, 1e-4);
        // γ may differ only between near-equal maxima.
        EXPECT_NEAR(q.at(a.filters[f].row, a.filters[f].col), b.filters[f].peak,
                    1e-4 * b.filters[f].peak);
      }
    }
  }
}

// B(Y) is looked up in two ways (the AVX-512 sweep permutes the table in registers for
// 16 pixels that all read 0..63, gathers otherwise): one frame from the uniform prior,
// where the posterior is B itself up to the transition, holds every CMO value and both
// kinds of 16-pixel block to the reference, with a table whose every bin differs.
TEST(HmmBankTest, EveryCmoValueGetsItsOwnLikelihoodRatio) {
  std::array<double, LikelihoodTable::kBins> ratios{};
  for (int y = 0; y < LikelihoodTable::kBins; ++y) ratios[y] = 0.05 + 0.37 * y + 1e-3 * y * y;
  const LikelihoodTable table(ratios);
  const int w = 80, h = 12;  // five 16-pixel blocks a row
  Image8 y(w, h, 0);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const int i = r * w + c;
      // Rows 0-3: 0..63 only; rows 4-7: every value; rows 8-11: dim blocks with one
      // bright pixel each (the gather for that block).
      y.at(r, c) = static_cast<uint8_t>(r < 4   ? i % 64
                                        : r < 8 ? (7 * i) % 256
                                                : (c % 16 == 5 ? 64 + r : i % 61));
    }
  }
  for (const int radius : {1, 2, 3}) {
    HmmConfig config;
    config.patch_radius = radius;
    HmmBank bank(config, table);
    HmmBankReference ref(config, table);
    for (int k = 0; k < 3; ++k) {
      bank.Step(y);
      ref.Step(y);
      for (int f = 0; f < kHmmNumFilters; ++f) {
        const ImageF& p = bank.posterior(f);
        const ImageT<double>& q = ref.posterior(f);
        for (size_t i = 0; i < q.size(); ++i) {
          ASSERT_NEAR(p.data()[i], q.data()[i], 2e-5 * q.data()[i] + 1e-12)
              << "R" << radius << " frame " << k << " filter " << f << " pixel " << i << " (CMO "
              << int{y.data()[i]} << ")";
        }
      }
    }
  }
}

// The strips' partial results are combined in row order (N_k from the row sums), so any
// thread count gives the same bits: eval and the shipped studies may run either.
TEST(HmmBankTest, ThreadCountsGiveIdenticalOutput) {
  for (int threads : {2, 3}) {
    HmmConfig one, many;
    many.num_threads = threads;
    HmmBank a(one, TrainedTable()), b(many, TrainedTable());
    Rng rng(8);
    for (int k = 0; k < 30; ++k) {
      const Image8 y = CmoFrame(80, 61, rng, 30 + 0.7 * k, 20 + k, 4);
      const HmmOutput& oa = a.Step(y);
      const HmmOutput& ob = b.Step(y);
      EXPECT_EQ(oa.dominant, ob.dominant);
      EXPECT_EQ(oa.row, ob.row);
      EXPECT_EQ(oa.col, ob.col);
      for (int f = 0; f < kHmmNumFilters; ++f) {
        EXPECT_EQ(oa.filters[f].eta, ob.filters[f].eta) << threads << " threads, frame " << k;
        EXPECT_EQ(oa.filters[f].peak, ob.filters[f].peak);
        EXPECT_EQ(a.posterior_mass(f), b.posterior_mass(f));
        const ImageF& pa = a.posterior_unnormalised(f);
        const ImageF& pb = b.posterior_unnormalised(f);
        ASSERT_EQ(0, std::memcmp(pa.data(), pb.data(), sizeof(float) * pa.size()))
            << threads << " threads, frame " << k << " filter " << f;
      }
    }
  }
}

// Stationary point, SNR 5 (PSF peak 10 DN over noise sigma 2 DN; its CMO value, 4..10 DN,
// overlaps the noise's tail): first within 2 px by frame 6, and within 2 px in >= 85 % of
// frames 6..60 (γ_k is a per-frame estimate: a noise spike or the quadrant patches' forward
// smear can move it a pixel too far in a frame). Measured over 10 seeds: first by frame 4,
// >= 89 %. At SNR 4 the share drops to about 75 %.
TEST(HmmBankTest, StationaryDimPointLocalisedWithinSixFrames) {
  constexpr int kMaxFrames = 6, kLast = 60;
  for (uint64_t seed : {1, 2, 3, 4, 5}) {
    HmmBank bank(HmmConfig{}, TrainedTable());
    Rng rng(seed);
    const double tr = 41.3, tc = 77.6;
    int first = 0, good_after = 0;
    for (int k = 1; k <= kLast; ++k) {
      const HmmOutput& out = bank.Step(CmoFrame(128, 96, rng, tr, tc, 5.0));
      const bool good = Distance(out.row, out.col, tr, tc) <= 2.0;
      if (good && first == 0) first = k;
      if (good && k >= kMaxFrames) ++good_after;
    }
    EXPECT_GE(first, 1) << "seed " << seed;
    EXPECT_LE(first, kMaxFrames) << "seed " << seed;
    EXPECT_GE(good_after, 0.85 * (kLast - kMaxFrames + 1)) << "seed " << seed;
  }
}

// 1 px/frame along each diagonal, SNR 6: within 2 px of the truth on every frame from
// frame 5 on, and the filter of that quadrant dominates on every frame from frame 10 on
// (measured over 5 seeds per diagonal: both from frame 3).
TEST(HmmBankTest, DiagonalMotionTrackedByMatchingQuadrant) {
  for (int f = 0; f < kHmmNumFilters; ++f) {
    for (int seed = 0; seed < 2; ++seed) {
      const double dr = (f & 2) ? 1 : -1, dc = (f & 1) ? 1 : -1;
      HmmBank bank(HmmConfig{}, TrainedTable());
      Rng rng(40 + f + 10 * seed);
      const double r0 = dr > 0 ? 10.2 : 85.7, c0 = dc > 0 ? 12.6 : 115.4;
      for (int k = 1; k <= 60; ++k) {
        const double tr = r0 + dr * k, tc = c0 + dc * k;
        const HmmOutput& out = bank.Step(CmoFrame(128, 96, rng, tr, tc, 6.0));
        if (k >= 5) {
          ASSERT_LE(Distance(out.row, out.col, tr, tc), 2.0) << "filter " << f << " frame " << k;
        }
        if (k >= 10) {
          ASSERT_EQ(out.dominant, f) << "frame " << k;
        }
      }
    }
  }
}

// Noise-only baseline: the largest η of a noise-only run over frames 30..150 (after the
// start-up from η_0). With a stationary target (SNR 4 trained table, SNR 5 default table)
// η exceeds baseline + 0.25 on every frame 30..150; an independent noise-only run stays
// below baseline + 0.25.
TEST(HmmBankTest, EtaRisesAboveNoiseBaselineOnlyWithTarget) {
  constexpr size_t kBurnIn = 30;
  constexpr double kMargin = 0.25;
  for (const bool default_table : {false, true}) {
    const LikelihoodTable table = default_table ? LikelihoodTable::Default() : TrainedTable();
    auto run = [&](uint64_t seed, double snr, std::vector<double>* etas) {
      HmmBank bank(HmmConfig{}, table);
      Rng rng(seed);
      for (int k = 0; k < 150; ++k) {
        etas->push_back(bank.Step(CmoFrame(96, 64, rng, 30.4, 50.2, snr)).eta);
      }
    };
    std::vector<double> noise, noise2, target;
    run(11, 0, &noise);
    run(12, 0, &noise2);
    run(13, default_table ? 5.0 : 4.0, &target);
    const double baseline = *std::max_element(noise.begin() + kBurnIn, noise.end());
    const double noise2_max = *std::max_element(noise2.begin() + kBurnIn, noise2.end());
    const double target_min = *std::min_element(target.begin() + kBurnIn, target.end());
    EXPECT_LT(noise2_max, baseline + kMargin) << "default table " << default_table;
    EXPECT_GT(target_min, baseline + kMargin) << "default table " << default_table;
  }
}

// 100 000 frames of pure noise, then of all-zero frames, then saturated frames: never a
// NaN/Inf/zero posterior value, finite η; afterwards a target is localised again.
TEST(HmmBankTest, NumericallySafeOverHundredThousandFramesAndRecovers) {
  constexpr int kW = 32, kH = 32, kFrames = 100000;
  Rng rng(77);
  std::vector<Image8> noise;
  for (int i = 0; i < 97; ++i) noise.push_back(CmoFrame(kW, kH, rng));
  const Image8 zeros(kW, kH, 0), saturated(kW, kH, 255);
  HmmBank bank(HmmConfig{}, TrainedTable());
  double max_ratio = 0;
  for (double r : TrainedTable().ratios()) max_ratio = std::max(max_ratio, r);
  // The documented floor: x̂ >= floor_relative / (N · max B) (N_k <= max B per frame).
  const float lowest = static_cast<float>(0.5 * HmmConfig{}.floor_relative / (kW * kH * max_ratio));
  ASSERT_GT(lowest, 1e-20f);
  bank.Step(noise[0]);
  const float* state_before = bank.posterior(0).data();

  auto check_state = [&](const char* phase, int k) {
    const HmmOutput& out = bank.output();
    ASSERT_EQ(bank.posterior(0).data(), state_before) << "reallocated";
    for (int f = 0; f < kHmmNumFilters; ++f) {
      ASSERT_TRUE(std::isfinite(out.filters[f].eta)) << phase << " frame " << k;
      ASSERT_TRUE(AllFiniteAtLeast(bank.posterior(f), lowest)) << phase << " frame " << k;
      ASSERT_NEAR(Sum(bank.posterior(f)), 1.0, 1e-5) << phase << " frame " << k;
    }
  };
  // Recovery: a stationary SNR-5 target is within 2 px by frame 10 and in >= 80 % of
  // frames 11..30.
  auto expect_recovery = [&](const char* phase) {
    const double tr = 20.4, tc = 9.7;
    int first = 0, good_after = 0;
    for (int k = 1; k <= 30; ++k) {
      const HmmOutput& out = bank.Step(CmoFrame(kW, kH, rng, tr, tc, 5.0));
      const bool good = Distance(out.row, out.col, tr, tc) <= 2.0;
      if (good && first == 0) first = k;
      if (good && k > 10) ++good_after;
    }
    EXPECT_GE(first, 1) << phase << ": target not found again";
    EXPECT_LE(first, 10) << phase;
    EXPECT_GE(good_after, 16) << phase;
  };

  for (int k = 0; k < kFrames; ++k) {
    bank.Step(noise[static_cast<size_t>((k * 31 + k / 97) % 97)]);
    if (k % 4999 == 0) check_state("noise", k);
  }
  check_state("noise", kFrames);
  expect_recovery("after noise");

  for (int k = 0; k < kFrames; ++k) {
    bank.Step(zeros);
    if (k % 4999 == 0) check_state("zeros", k);
  }
  check_state("zeros", kFrames);
  expect_recovery("after zeros");

  for (int k = 0; k < 10000; ++k) bank.Step(saturated);
  check_state("saturated", 10000);
  expect_recovery("after saturated");
}

// A loaded table may hold any positive finite ratios; the bank clamps B to [1e-6, 1e6]
// and stays finite and normalised.
TEST(HmmBankTest, ExtremeLikelihoodTableStaysFinite) {
  std::array<double, LikelihoodTable::kBins> ratios;
  for (int y = 0; y < LikelihoodTable::kBins; ++y) ratios[y] = y % 2 ? 1e300 : 1e-300;
  const LikelihoodTable extreme(ratios);
  HmmConfig config;
  config.num_threads = 2;
  HmmBank bank(config, extreme);
  HmmBankReference ref(config, extreme);
  Rng rng(21);
  for (int k = 0; k < 2000; ++k) {
    Image8 y(33, 20);
    for (size_t i = 0; i < y.size(); ++i) {
      y.data()[i] = static_cast<uint8_t>(rng.UniformInt(0, 255));
    }
    const HmmOutput& out = bank.Step(y);
    if (k < 20) {
      ASSERT_NEAR(out.eta, ref.Step(y).eta, 1e-3);
    }
    ASSERT_TRUE(std::isfinite(out.eta)) << k;
  }
  for (int f = 0; f < kHmmNumFilters; ++f) {
    EXPECT_TRUE(AllFiniteAtLeast(bank.posterior(f), 1e-30f));
    EXPECT_NEAR(Sum(bank.posterior(f)), 1.0, 1e-5);
  }
}

TEST(HmmBankTest, TinyImagesAndSizeRules) {
  HmmBank bank;
  const Image8 one(1, 1, 7);
  for (int k = 0; k < 100; ++k) bank.Step(one);
  EXPECT_NEAR(bank.posterior(0).at(0, 0), 1.0f, 1e-6);
  EXPECT_TRUE(std::isfinite(bank.output().eta));
  EXPECT_EQ(bank.output().frame, 100);
  EXPECT_THROW(bank.Step(Image8(2, 1)), Error);
  EXPECT_THROW(bank.Step(Image8()), Error);
  EXPECT_THROW(bank.posterior(4), Error);
  bank.Reset();
  EXPECT_NO_THROW(bank.Step(Image8(3, 2, 1)));
  EXPECT_EQ(bank.output().frame, 1);
  EXPECT_EQ(bank.posterior(3).width(), 3);
}

TEST(HmmBankTest, ResetRestartsIdentically) {
  Rng rng(3);
  std::vector<Image8> frames;
  for (int k = 0; k < 12; ++k) frames.push_back(CmoFrame(40, 30, rng, 12, 14, 4));
  HmmBank bank(HmmConfig{}, TrainedTable());
  std::vector<double> first;
  for (const Image8& y : frames) first.push_back(bank.Step(y).eta);
  bank.Reset();
  for (size_t k = 0; k < frames.size(); ++k) EXPECT_EQ(bank.Step(frames[k]).eta, first[k]);
}

// ---- masked steps (valid_mask.h)

// A mask with a `border` px invalid frame around it, as a stabilising warp leaves.
Image8 BorderMask(int w, int h, int border) {
  Image8 m(w, h, 0);
  for (int r = border; r < h - border; ++r) {
    for (int c = border; c < w - border; ++c) m.at(r, c) = 255;
  }
  return m;
}

// CMO content that would be the strongest target in the frame: a 3x3 blob of CMO 40.
void PaintBlob(Image8* y, int row, int col) {
  for (int r = row - 1; r <= row + 1; ++r) {
    for (int c = col - 1; c <= col + 1; ++c) y->at(r, c) = 40;
  }
}

TEST(HmmBankTest, AllValidMaskIsBitIdenticalToNoMask) {
  for (int threads : {1, 2}) {
    HmmConfig config;
    config.num_threads = threads;
    HmmBank plain(config, TrainedTable()), masked(config, TrainedTable());
    const Image8 all(61, 40, 255);
    Rng rng(17);
    for (int k = 0; k < 20; ++k) {
      const Image8 y = CmoFrame(61, 40, rng, 20 + 0.5 * k, 15 + 0.5 * k, 4);
      const HmmOutput& a = plain.Step(y);
      const HmmOutput& b = masked.Step(y, &all);
      ASSERT_EQ(a.eta, b.eta) << "frame " << k;
      ASSERT_EQ(a.row, b.row);
      ASSERT_EQ(a.col, b.col);
      for (int f = 0; f < kHmmNumFilters; ++f) {
        const ImageF& p = plain.posterior_unnormalised(f);
        const ImageF& q = masked.posterior_unnormalised(f);
        ASSERT_TRUE(std::equal(p.data(), p.data() + p.size(), q.data())) << "frame " << k;
        ASSERT_EQ(plain.posterior_mass(f), masked.posterior_mass(f));
      }
    }
  }
}

// A bright blob inside the masked border, the target inside: masked pixels are exactly 0,
// never γ_k, and the bank matches the reference run with the same mask.
TEST(HmmBankTest, MaskedBorderIsNeverTheEstimateAndMatchesReference) {
  for (int radius : {1, 2, 3}) {
    for (int threads : {1, 2}) {
      HmmConfig config;
      config.patch_radius = radius;
      config.num_threads = threads;
      HmmBank bank(config, TrainedTable());
      HmmBankReference ref(config, TrainedTable());
      HmmBank unmasked(config, TrainedTable());
      const int w = 53, h = 41, border = 5;
      const Image8 valid = BorderMask(w, h, border);
      Rng rng(5 + radius);
      int unmasked_on_blob = 0;
      for (int k = 0; k < 25; ++k) {
        Image8 y = CmoFrame(w, h, rng, 20, 26, k < 12 ? 0 : 3);
        PaintBlob(&y, 2, 2);  // top-left corner, where the first maximum would be taken
        const HmmOutput& a = bank.Step(y, &valid);
        const HmmOutput& b = ref.Step(y, &valid);
        const HmmOutput& u = unmasked.Step(y);
        unmasked_on_blob += u.row <= 3 && u.col <= 3;
        for (int f = 0; f < kHmmNumFilters; ++f) {
          const HmmFilterOutput& o = a.filters[f];
          ASSERT_NE(valid.at(o.row, o.col), 0) << "R" << radius << " frame " << k << " f " << f;
          const ImageF& p = bank.posterior(f);
          const ImageT<double>& q = ref.posterior(f);
          double qmax = 0, worst = 0;
          for (size_t i = 0; i < q.size(); ++i) qmax = std::max(qmax, q.data()[i]);
          for (int r = 0; r < h; ++r) {
            for (int c = 0; c < w; ++c) {
              if (valid.at(r, c) == 0) {
                ASSERT_EQ(p.at(r, c), 0.0f);
              }
              worst = std::max(worst, std::abs(p.at(r, c) - q.at(r, c)));
            }
          }
          ASSERT_LE(worst, 2e-5 * qmax + 1e-12) << "R" << radius << " frame " << k;
          ASSERT_NEAR(o.eta, b.filters[f].eta, 1e-4);
        }
      }
      // Not vacuous: without the mask the blob is the estimate.
      EXPECT_GT(unmasked_on_blob, 5) << "R" << radius;
    }
  }
}

TEST(HmmBankTest, MaskOfWrongSizeOrAllMaskedIsRefused) {
  HmmBank bank;
  const Image8 y(8, 6, 0);
  const Image8 small(8, 5, 255), none(8, 6, 0);
  EXPECT_THROW(bank.Step(y, &small), Error);
  EXPECT_THROW(bank.Step(y, &none), Error);
  EXPECT_NO_THROW(bank.Step(y, nullptr));
}

}  // namespace
}  // namespace daasim::detector
