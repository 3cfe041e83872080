#include "daasim/detector/viterbi.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "daasim/core/error.h"
#include "daasim/core/rng.h"

namespace daasim::detector {
namespace {

// With β = 0.75 and a point of value 64 that the matching cell follows, the statistic
// at frame k >= 2 is S_k = 16 + 0.75·S_{k-1} = 64·(1 - 0.75^(k-1)); every value below is
// a multiple of 1/256, so the Q8.8 arithmetic (β_q = 0.75 exactly) holds it without
// rounding and the goldens are exact, as in real arithmetic.
const float kTrack[] = {0.0f, 16.0f, 28.0f, 37.0f, 43.75f, 48.8125f};

Image8 PointFrame(int w, int h, int row, int col, uint8_t value = 64) {
  Image8 y(w, h, 0);
  y.at(row, col) = value;
  return y;
}

struct Motion {
  int drow, dcol;
  const char* name;
};

// A point crossing a 6×6 frame one pixel per frame along a quadrant diagonal or an axis.
void ExpectTracked(const Motion& m, std::vector<int> matching_cells) {
  SCOPED_TRACE(m.name);
  ViterbiFilter filter;
  const int r0 = m.drow > 0 ? 0 : m.drow < 0 ? 5 : 2;
  const int c0 = m.dcol > 0 ? 0 : m.dcol < 0 ? 5 : 3;
  for (int k = 1; k <= 6; ++k) {
    const int r = r0 + (k - 1) * m.drow, c = c0 + (k - 1) * m.dcol;
    const ViterbiOutput& out = filter.Step(PointFrame(6, 6, r, c));
    SCOPED_TRACE("frame " + std::to_string(k));
    EXPECT_EQ(out.frame, k);
    EXPECT_EQ(out.statistic, kTrack[k - 1]);
    if (k == 1) {
      EXPECT_EQ(out.row, 0);  // D_1 = 0: every pixel ties, the first wins
      EXPECT_EQ(out.col, 0);
      continue;
    }
    EXPECT_EQ(out.row, r);
    EXPECT_EQ(out.col, c);
    for (int cell = 0; cell < 4; ++cell) {
      const bool matching =
          std::find(matching_cells.begin(), matching_cells.end(), cell) != matching_cells.end();
      const float value = filter.cell(cell).at(r, c);
      if (matching) {
        EXPECT_EQ(value, kTrack[k - 1]) << "cell " << cell;
      } else if (k >= 3) {
        EXPECT_LT(value, kTrack[k - 1]) << "cell " << cell;
      }
    }
    EXPECT_EQ(filter.dmax().at(r, c), kTrack[k - 1]);
  }
}

TEST(ViterbiTest, GoldenDiagonalMotionPerQuadrant) {
  // kViterbiCells: 0 (+row,+col), 1 (+row,-col), 2 (-row,+col), 3 (-row,-col).
  ExpectTracked({+1, +1, "down-right"}, {0});
  ExpectTracked({+1, -1, "down-left"}, {1});
  ExpectTracked({-1, +1, "up-right"}, {2});
  ExpectTracked({-1, -1, "up-left"}, {3});
}

TEST(ViterbiTest, GoldenAxisMotion) {
  // Motion along an axis lies in two quadrants: both cells integrate it fully.
  ExpectTracked({+1, 0, "down"}, {0, 1});
  ExpectTracked({-1, 0, "up"}, {2, 3});
  ExpectTracked({0, +1, "right"}, {0, 2});
  ExpectTracked({0, -1, "left"}, {1, 3});
}

TEST(ViterbiTest, GoldenStationaryPointEveryCell) {
  ViterbiFilter filter;
  for (int k = 1; k <= 6; ++k) {
    const ViterbiOutput& out = filter.Step(PointFrame(6, 6, 2, 3));
    EXPECT_EQ(out.statistic, kTrack[k - 1]);
    for (int c = 0; c < 4; ++c) EXPECT_EQ(filter.cell(c).at(2, 3), kTrack[k - 1]);
  }
}

TEST(ViterbiTest, GoldenFullImagesAfterOneImpulse) {
  // Frame 2: 64 at (1,1) -> D = 16 there. Frame 3: Y = 0 -> each cell carries 0.75·16 = 12
  // to the pixels whose backward set holds (1,1); together they cover the 3×3 block.
  ViterbiFilter filter(ViterbiConfig{0.75, 1, 1});
  filter.Step(Image8(4, 4, 0));
  filter.Step(PointFrame(4, 4, 1, 1));
  const ViterbiOutput out = filter.Step(Image8(4, 4, 0));
  const int expected_cell[4][4][4] = {
      // cell 0 (+,+): (1,1),(1,2),(2,1),(2,2)
      {{0, 0, 0, 0}, {0, 12, 12, 0}, {0, 12, 12, 0}, {0, 0, 0, 0}},
      // cell 1 (+,-): (1,0),(1,1),(2,0),(2,1)
      {{0, 0, 0, 0}, {12, 12, 0, 0}, {12, 12, 0, 0}, {0, 0, 0, 0}},
      // cell 2 (-,+): (0,1),(0,2),(1,1),(1,2)
      {{0, 12, 12, 0}, {0, 12, 12, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}},
      // cell 3 (-,-): (0,0),(0,1),(1,0),(1,1)
      {{12, 12, 0, 0}, {12, 12, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}},
  };
  for (int c = 0; c < 4; ++c) {
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) {
        EXPECT_EQ(filter.cell(c).at(i, j), expected_cell[c][i][j]) << c << " " << i << " " << j;
        const float dmax = (i <= 2 && j <= 2) ? 12.0f : 0.0f;
        EXPECT_EQ(filter.dmax().at(i, j), dmax);
        // NMS radius 1: the plateau of 12s all survive (ties are kept); zeros are zero.
        EXPECT_EQ(filter.suppressed().at(i, j), dmax);
      }
    }
  }
  EXPECT_EQ(out.statistic, 12.0f);
  EXPECT_EQ(out.row, 0);  // ties: first in row-major order
  EXPECT_EQ(out.col, 0);
}

TEST(ViterbiTest, OutsideNeighboursAreNotInTheSet) {
  // A point in the top-left corner: cell 0's backward set there is only the pixel
  // itself, so nothing from outside leaks in and the corner integrates like a
  // stationary point.
  ViterbiFilter filter;
  for (int k = 1; k <= 4; ++k) filter.Step(PointFrame(5, 5, 0, 0));
  EXPECT_EQ(filter.cell(0).at(0, 0), kTrack[3]);
  EXPECT_EQ(filter.cell(0).at(0, 1), 0.75f * kTrack[2]);  // from (0,0) one frame back
}

TEST(ViterbiTest, FirstFrameIsNotIntegrated) {
  ViterbiFilter filter;
  const ViterbiOutput& out = filter.Step(Image8(8, 5, 200));
  EXPECT_EQ(out.frame, 1);
  EXPECT_EQ(out.statistic, 0.0f);
  EXPECT_EQ(filter.dmax(), ImageF(8, 5, 0.0f));
  EXPECT_EQ(filter.Step(Image8(8, 5, 200)).statistic, 50.0f);
}

TEST(ViterbiTest, NonMaximalSuppressionAndPeaks) {
  ViterbiFilter filter(ViterbiConfig{0.75, 1, 1});
  Image8 y(7, 7, 0);
  y.at(1, 1) = 64;  // 16
  y.at(1, 2) = 32;  // 8, next to a larger one: suppressed
  y.at(4, 4) = 32;  // 8, alone: survives
  y.at(6, 0) = 4;   // 1, corner
  filter.Step(y);
  filter.Step(y);
  const ImageF& s = filter.suppressed();
  EXPECT_EQ(s.at(1, 1), 16.0f);
  EXPECT_EQ(s.at(1, 2), 0.0f);
  EXPECT_EQ(s.at(4, 4), 8.0f);
  EXPECT_EQ(s.at(6, 0), 1.0f);
  EXPECT_EQ(filter.nms_keep().at(1, 1), 1);
  EXPECT_EQ(filter.nms_keep().at(1, 2), 0);
  EXPECT_EQ(filter.nms_keep().at(6, 6), 1);  // zeros in a zero window are kept (value 0)
  std::vector<ViterbiPeak> peaks;
  filter.Peaks(0.5f, 10, &peaks);
  ASSERT_EQ(peaks.size(), 3u);
  EXPECT_EQ(peaks[0].value, 16.0f);
  EXPECT_EQ(peaks[0].row, 1);
  EXPECT_EQ(peaks[0].col, 1);
  EXPECT_EQ(peaks[1].row, 4);
  EXPECT_EQ(peaks[2].row, 6);
  filter.Peaks(2.0f, 1, &peaks);
  ASSERT_EQ(peaks.size(), 1u);
  EXPECT_EQ(peaks[0].value, 16.0f);
}

// Noise, a few bright points, and a moving point: the case the fast path must agree
// with the reference on, bit for bit, for every image it exposes.
std::vector<Image8> NoiseSequence(int w, int h, int frames, uint64_t seed) {
  Rng rng(seed);
  std::vector<Image8> seq;
  for (int k = 0; k < frames; ++k) {
    Image8 y(w, h);
    for (size_t i = 0; i < y.size(); ++i) {
      y.data()[i] = static_cast<uint8_t>(std::min(255.0, std::abs(rng.Normal(0, 12))));
    }
    y.at((k * 7) % h, (k * 3) % w) = 255;
    y.at(rng.UniformInt(0, h - 1), rng.UniformInt(0, w - 1)) = 180;
    seq.push_back(std::move(y));
  }
  return seq;
}

TEST(ViterbiTest, FastEqualsReferenceExactly) {
  struct Case {
    int w, h, threads, radius;
    double beta;
  };
  const Case cases[] = {{1, 1, 1, 2, 0.75},    {1, 7, 2, 1, 0.75},    {7, 1, 1, 2, 0.75},
                        {2, 2, 3, 1, 0.75},    {6, 6, 1, 2, 0.75},    {6, 6, 2, 0, 0.5},
                        {33, 17, 1, 3, 0.9},   {33, 17, 2, 2, 0.3},   {33, 17, 5, 1, 0.75},
                        {129, 96, 1, 2, 0.75}, {129, 96, 2, 2, 0.75}, {3, 40, 4, 2, 0.6},
                        {50, 30, 2, 5, 0.75},  {50, 30, 1, 20, 0.75}, {17, 9, 3, 3, 0.8}};
  uint64_t seed = 1;
  for (const Case& c : cases) {
    SCOPED_TRACE(std::to_string(c.w) + "x" + std::to_string(c.h) + " threads " +
                 std::to_string(c.threads) + " radius " + std::to_string(c.radius));
    const ViterbiConfig config{c.beta, c.radius, c.threads};
    ViterbiFilter fast(config);
    ViterbiReference ref(config);
    for (const Image8& y : NoiseSequence(c.w, c.h, 12, seed++)) {
      const ViterbiOutput a = fast.Step(y);
      const ViterbiOutput b = ref.Step(y);
      ASSERT_EQ(a.frame, b.frame);
      ASSERT_EQ(a.statistic, b.statistic);
      ASSERT_EQ(a.row, b.row);
      ASSERT_EQ(a.col, b.col);
      for (int i = 0; i < 4; ++i) ASSERT_EQ(fast.state(i), ref.state(i)) << "cell " << i;
      ASSERT_EQ(fast.dmax(), ref.dmax());
      ASSERT_EQ(fast.suppressed(), ref.suppressed());
      // The sweep's per-row sums and maxima of D_max (state units), exactly.
      ASSERT_EQ(fast.dmax_row_sums().size(), static_cast<size_t>(c.h));
      for (int i = 0; i < c.h; ++i) {
        double sum = 0, max = 0;
        for (int j = 0; j < c.w; ++j) {
          sum += fast.dmax_state().at(i, j);
          max = std::max<double>(max, fast.dmax_state().at(i, j));
        }
        ASSERT_EQ(fast.dmax_row_sums()[i], sum) << "row " << i;
        ASSERT_EQ(fast.dmax_row_maxima()[i], max) << "row " << i;
      }
    }
  }
}

TEST(ViterbiTest, BetaQuantisation) {
  EXPECT_EQ(ViterbiBetaQ16(0.75), 49152u);  // exact
  EXPECT_EQ(ViterbiBetaQ16(0.5), 32768u);
  EXPECT_EQ(ViterbiBetaQ16(0.3), 19661u);       // 0.3·2^16 = 19660.8
  EXPECT_EQ(ViterbiBetaQ16(1e-9), 1u);          // clamped: β_q > 0 ...
  EXPECT_EQ(ViterbiBetaQ16(1 - 1e-9), 65535u);  // ... and < 1
  for (double beta : {0.01, 0.3, 0.6, 0.75, 0.9, 0.99}) {
    EXPECT_LE(std::abs(ViterbiBetaQ16(beta) / 65536.0 - beta), 0x1p-17) << beta;
  }
}

// On a 1×1 image every cell's backward set is the pixel itself, so each step is the
// documented integer rule D_k = (A·256·Y + B·D_{k-1} + 2^15) >> 16, evaluated here
// plainly in uint32; the filter evaluates it from 16-bit halves (viterbi.cc), and the
// two must agree on every step. Runs of 0 and 255 drive D to both ends of its range.
TEST(ViterbiTest, StepIsTheDocumentedIntegerRule) {
  for (double beta : {1e-9, 0.3, 0.75, 0.9, 0.999, 1 - 1e-9}) {
    SCOPED_TRACE("beta " + std::to_string(beta));
    const uint32_t b = ViterbiBetaQ16(beta), a = 65536 - b;
    ViterbiFilter fast(ViterbiConfig{beta, 1, 1});
    ViterbiReference ref(ViterbiConfig{beta, 1, 1});
    Image8 y(1, 1, 0);
    fast.Step(y);
    ref.Step(y);
    Rng rng(11);
    uint32_t d = 0;
    for (int k = 0; k < 6000; ++k) {
      const int phase = k / 500 % 4;  // noise, saturated, noise, dark
      y.at(0, 0) = phase == 1 ? 255 : phase == 3 ? 0 : static_cast<uint8_t>(rng.UniformInt(0, 255));
      d = (a * 256 * y.at(0, 0) + b * d + 0x8000) >> 16;
      fast.Step(y);
      ref.Step(y);
      for (int c = 0; c < 4; ++c) {
        ASSERT_EQ(fast.state(c).at(0, 0), d) << "frame " << k << " cell " << c;
        ASSERT_EQ(ref.state(c).at(0, 0), d) << "frame " << k << " cell " << c;
      }
      ASSERT_LE(d, 255u * 256);
    }
  }
}

// The paper's recursion in double precision, cell by cell, with the same backward sets
// and D_1 = 0.
class ExactViterbi {
 public:
  explicit ExactViterbi(double beta) : beta_(beta) {}
  void Step(const Image8& y) {
    const int w = y.width(), h = y.height();
    if (frame_++ == 0) {
      for (auto& d : cells_) d.assign(static_cast<size_t>(w) * h, 0.0);
      return;
    }
    for (int c = 0; c < 4; ++c) {
      const std::vector<double> prev = cells_[c];
      const int dr = kViterbiCells[c].drow, dc = kViterbiCells[c].dcol;
      for (int i = 0; i < h; ++i) {
        for (int j = 0; j < w; ++j) {
          double m = prev[i * w + j];
          const int ii = i - dr, jj = j - dc;
          if (ii >= 0 && ii < h) m = std::max(m, prev[ii * w + j]);
          if (jj >= 0 && jj < w) m = std::max(m, prev[i * w + jj]);
          if (ii >= 0 && ii < h && jj >= 0 && jj < w) m = std::max(m, prev[ii * w + jj]);
          cells_[c][i * w + j] = (1 - beta_) * y.at(i, j) + beta_ * m;
        }
      }
    }
  }
  double at(int c, size_t n) const { return cells_[c][n]; }

 private:
  double beta_;
  long frame_ = 0;
  std::array<std::vector<double>, 4> cells_;
};

// Each step rounds to the nearest 1/256 (error <= 1/512) and the max is 1-Lipschitz, so
// with β_q = B/2^16 the error obeys e_k <= β_q·e_{k-1} + 1/512, e_1 = 0: e_k <
// 1/(512·(1-β_q)) for every k. Against the recursion with the real β it grows by the
// quantisation of β: D_k(β) - D_k(β_q) = (β_q-β)·(Y - m_q) + β·(m - m_q), m and m_q the
// two recursions' backward-set maxima, |Y - m_q| <= 255: it adds 255·|β - β_q|/(1-β).
TEST(ViterbiTest, FixedPointWithinBoundOfExactRecursion) {
  for (double beta : {0.3, 0.75, 0.9, 0.97}) {
    SCOPED_TRACE("beta " + std::to_string(beta));
    const double beta_q = ViterbiBetaQ16(beta) / 65536.0;
    const double bound_q = 1 / (512 * (1 - beta_q));
    const double bound = bound_q + 255 * std::abs(beta - beta_q) / (1 - beta);
    ViterbiFilter fast(ViterbiConfig{beta, 2, 1});
    ExactViterbi exact(beta), exact_q(beta_q);
    double worst_q = 0, worst = 0;
    for (const Image8& y : NoiseSequence(41, 23, 200, 5)) {
      fast.Step(y);
      exact.Step(y);
      exact_q.Step(y);
      for (int c = 0; c < 4; ++c) {
        const ImageF d = fast.cell(c);
        for (size_t n = 0; n < d.size(); ++n) {
          worst_q = std::max(worst_q, std::abs(d.data()[n] - exact_q.at(c, n)));
          worst = std::max(worst, std::abs(d.data()[n] - exact.at(c, n)));
        }
      }
    }
    EXPECT_LT(worst_q, bound_q);
    EXPECT_LE(worst, bound);
    EXPECT_GT(worst_q, 0.0);  // the test does exercise rounding
  }
}

TEST(ViterbiTest, FullFrameTwoThreadsEqualsReference) {
  ViterbiFilter fast(ViterbiConfig{0.75, 2, 2});
  ViterbiReference ref;
  for (const Image8& y : NoiseSequence(1024, 768, 4, 77)) {
    const ViterbiOutput a = fast.Step(y);
    const ViterbiOutput b = ref.Step(y);
    EXPECT_EQ(a.statistic, b.statistic);
    EXPECT_EQ(a.row, b.row);
    EXPECT_EQ(a.col, b.col);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(fast.state(i), ref.state(i)) << "cell " << i;
    EXPECT_EQ(fast.dmax(), ref.dmax());
    EXPECT_EQ(fast.suppressed(), ref.suppressed());
  }
}

TEST(ViterbiTest, SizeChangeThrowsAndResetAllowsIt) {
  ViterbiFilter filter;
  filter.Step(Image8(8, 6));
  filter.Step(Image8(8, 6));
  try {
    filter.Step(Image8(6, 8));
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "ViterbiFilter::Step");
    EXPECT_EQ(e.value(), "6x8 after 8x6");
  }
  filter.Reset();
  EXPECT_EQ(filter.Step(Image8(6, 8)).frame, 1);
  EXPECT_EQ(filter.Step(PointFrame(6, 8, 7, 5)).statistic, 16.0f);
  EXPECT_THROW(filter.Step(Image8{}), Error);
}

TEST(ViterbiTest, ResetForgetsHistory) {
  ViterbiFilter filter;
  for (int k = 0; k < 5; ++k) filter.Step(PointFrame(6, 6, 2, 2));
  filter.Reset();
  EXPECT_EQ(filter.output().frame, 0);
  EXPECT_EQ(filter.Step(PointFrame(6, 6, 2, 2)).statistic, 0.0f);
  EXPECT_EQ(filter.Step(PointFrame(6, 6, 2, 2)).statistic, 16.0f);
}

TEST(ViterbiTest, ValidateNamesTheField) {
  auto where = [](const ViterbiConfig& c) {
    try {
      c.Validate();
    } catch (const Error& e) {
      return e.where() + "=" + e.value();
    }
    return std::string("ok");
  };
  EXPECT_EQ(where(ViterbiConfig{}), "ok");
  EXPECT_EQ(where(ViterbiConfig{0.0}), "ViterbiConfig.beta=0");
  EXPECT_EQ(where(ViterbiConfig{1.0}), "ViterbiConfig.beta=1");
  EXPECT_EQ(where(ViterbiConfig{0.75, -1}), "ViterbiConfig.nms_radius=-1");
  EXPECT_EQ(where(ViterbiConfig{0.75, 2, 0}), "ViterbiConfig.num_threads=0");
  EXPECT_THROW(ViterbiFilter(ViterbiConfig{1.5}), Error);
  // Wider than the uint32 row sums allow: a clear error, not a wrong sum.
  ViterbiFilter wide;
  EXPECT_NO_THROW(wide.Step(Image8(kViterbiMaxWidth, 1, 0)));
  ViterbiFilter too_wide;
  EXPECT_THROW(too_wide.Step(Image8(kViterbiMaxWidth + 1, 1, 0)), Error);
  ViterbiFilter filter;
  EXPECT_THROW(filter.cell(4), Error);
  EXPECT_THROW(filter.state(-1), Error);
}

// ---- masked steps (valid_mask.h)

// A random mask: a frame of `border` px masked, plus scattered masked pixels inside.
Image8 RandomMask(int w, int h, int border, uint64_t seed) {
  Rng rng(seed);
  Image8 m(w, h, 255);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const bool edge = r < border || c < border || r >= h - border || c >= w - border;
      if (edge || rng.Uniform(0, 1) < 0.05) m.at(r, c) = 0;
    }
  }
  m.at(h / 2, w / 2) = 255;  // keeps at least one pixel
  return m;
}

TEST(ViterbiTest, MaskedStepEqualsReferenceAndAllValidEqualsNoMask) {
  struct Case {
    int w, h, threads, radius, border;
  };
  const Case cases[] = {{1, 1, 1, 2, 0},   {7, 5, 1, 1, 1},    {33, 17, 2, 2, 3},
                        {33, 17, 1, 3, 2}, {129, 96, 2, 2, 6}, {50, 30, 2, 5, 4}};
  uint64_t seed = 41;
  for (const Case& c : cases) {
    SCOPED_TRACE(std::to_string(c.w) + "x" + std::to_string(c.h) + " threads " +
                 std::to_string(c.threads));
    const ViterbiConfig config{0.75, c.radius, c.threads};
    ViterbiFilter fast(config), plain(config), all_valid(config);
    ViterbiReference ref(config);
    const Image8 valid = RandomMask(c.w, c.h, c.border, seed), all(c.w, c.h, 255);
    for (const Image8& y : NoiseSequence(c.w, c.h, 12, seed++)) {
      const ViterbiOutput a = fast.Step(y, &valid);
      const ViterbiOutput b = ref.Step(y, &valid);
      ASSERT_EQ(a.statistic, b.statistic);
      ASSERT_EQ(a.row, b.row);
      ASSERT_EQ(a.col, b.col);
      ASSERT_NE(valid.at(a.row, a.col), 0);
      for (int i = 0; i < 4; ++i) ASSERT_EQ(fast.state(i), ref.state(i)) << "cell " << i;
      ASSERT_EQ(fast.suppressed(), ref.suppressed());
      for (int i = 0; i < c.h; ++i) {
        for (int j = 0; j < c.w; ++j) {
          if (valid.at(i, j) == 0) {
            ASSERT_EQ(fast.dmax_state().at(i, j), 0);
          }
        }
      }
      const ViterbiOutput p = plain.Step(y);
      const ViterbiOutput q = all_valid.Step(y, &all);
      ASSERT_EQ(p.statistic, q.statistic);
      ASSERT_EQ(p.row, q.row);
      ASSERT_EQ(p.col, q.col);
      for (int i = 0; i < 4; ++i) ASSERT_EQ(plain.state(i), all_valid.state(i));
      ASSERT_EQ(plain.nms_keep(), all_valid.nms_keep());
    }
  }
}

// A bright blob in the masked border: never the estimate, never a peak; without the mask
// it is both.
TEST(ViterbiTest, BrightBlobInMaskedBorderIsNeverTheEstimate) {
  const int w = 40, h = 30, border = 4;
  Image8 valid(w, h, 0);
  for (int r = border; r < h - border; ++r) {
    for (int c = border; c < w - border; ++c) valid.at(r, c) = 255;
  }
  ViterbiFilter masked, unmasked;
  const Image8 small_mask(w - 1, h, 255), none_masked(w, h, 0);
  std::vector<ViterbiPeak> peaks;
  int unmasked_on_blob = 0;
  for (int k = 0; k < 10; ++k) {
    Image8 y(w, h, 0);
    for (int r = 1; r <= 3; ++r) {
      for (int c = 1; c <= 3; ++c) y.at(r, c) = 200;
    }
    y.at(15, 20) = 30;  // a faint target inside
    const ViterbiOutput m = masked.Step(y, &valid);
    const ViterbiOutput u = unmasked.Step(y);
    ASSERT_NE(valid.at(m.row, m.col), 0) << "frame " << k;
    masked.Peaks(0, 100, &peaks);
    for (const ViterbiPeak& p : peaks) ASSERT_NE(valid.at(p.row, p.col), 0);
    if (k > 0) {
      EXPECT_EQ(m.row, 15);
      EXPECT_EQ(m.col, 20);
    }
    unmasked_on_blob += u.row <= 3 && u.col <= 3 && u.statistic > 30;
  }
  EXPECT_GT(unmasked_on_blob, 5);
  EXPECT_THROW(masked.Step(Image8(w, h, 0), &small_mask), Error);
  EXPECT_THROW(masked.Step(Image8(w, h, 0), &none_masked), Error);
}

// NMS runs on demand, on the first query after a Step: asked on some frames only, and
// first through each of its three accessors, it is that of the frame just stepped.
TEST(ViterbiTest, OnDemandNmsIsThatOfTheLatestFrame) {
  const ViterbiConfig config{0.75, 2, 2};
  ViterbiFilter fast(config);
  ViterbiReference ref(config);
  int k = 0;
  for (const Image8& y : NoiseSequence(40, 30, 12, 77)) {
    fast.Step(y);
    ref.Step(y);
    const int query = k++ % 4;  // 3: not asked this frame
    if (query == 0) {
      ASSERT_EQ(fast.suppressed(), ref.suppressed()) << "frame " << k;
    } else if (query == 1) {
      const Image8& keep = fast.nms_keep();
      const ImageF& d = ref.dmax();
      for (int i = 0; i < 30; ++i) {
        for (int j = 0; j < 40; ++j) {
          bool is_max = true;  // against the 5x5 in-image window, as the reference does
          for (int ii = std::max(0, i - 2); ii <= std::min(29, i + 2); ++ii) {
            for (int jj = std::max(0, j - 2); jj <= std::min(39, j + 2); ++jj) {
              is_max = is_max && d.at(ii, jj) <= d.at(i, j);
            }
          }
          ASSERT_EQ(keep.at(i, j) != 0, is_max) << "frame " << k << " at " << i << "," << j;
        }
      }
    } else if (query == 2) {
      std::vector<ViterbiPeak> peaks;
      fast.Peaks(0.0f, 1 << 20, &peaks);
      size_t expected = 0;
      for (int i = 0; i < 30; ++i) {
        for (int j = 0; j < 40; ++j) expected += ref.suppressed().at(i, j) > 0;
      }
      ASSERT_EQ(peaks.size(), expected) << "frame " << k;
    }
  }
}

}  // namespace
}  // namespace daasim::detector
