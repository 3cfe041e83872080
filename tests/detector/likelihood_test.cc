#include "daasim/detector/likelihood.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "daasim/core/error.h"
#include "daasim/core/rng.h"

namespace daasim::detector {
namespace {

using Bins = std::array<double, LikelihoodTable::kBins>;

TEST(LikelihoodTableTest, DefaultIsPositiveAndFavoursHighCmoValues) {
  const LikelihoodTable t = LikelihoodTable::Default();
  for (int y = 0; y < LikelihoodTable::kBins; ++y) {
    EXPECT_TRUE(std::isfinite(t.ratio(y)) && t.ratio(y) > 0) << y;
  }
  // The documented values (docs/detector_hmm.md): noise-like CMO values count against a
  // target, values beyond ~4 noise sigmas strongly for it, bounded by the clutter tail.
  EXPECT_LT(t.ratio(0), 0.1);
  EXPECT_LT(t.ratio(2), 0.1);
  EXPECT_LT(t.ratio(6), 1.0);
  EXPECT_GT(t.ratio(10), 5.0);
  EXPECT_GT(t.ratio(20), 500.0);
  EXPECT_LT(t.ratio(255), 1500.0);
  for (int y = 3; y < LikelihoodTable::kBins; ++y) {
    EXPECT_GE(t.ratio(y), t.ratio(y - 1) * (1 - 1e-9)) << y;  // plateau: rounding only
  }
}

TEST(LikelihoodTableTest, ConstructorAndModelRejectBadValues) {
  Bins r;
  r.fill(1.0);
  r[17] = 0;
  EXPECT_THROW(LikelihoodTable{r}, Error);
  r[17] = NAN;
  EXPECT_THROW(LikelihoodTable{r}, Error);
  LikelihoodModel m;
  m.background_clutter = 0;
  try {
    LikelihoodTable::FromModel(m);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "LikelihoodModel.background_clutter");
  }
  LikelihoodTrainingConfig c;
  c.laplace_alpha = 0;
  EXPECT_THROW(LikelihoodTrainer{c}, Error);
  c = {};
  c.smoothing_radius = -1;
  EXPECT_THROW(LikelihoodTrainer{c}, Error);
}

// Known distributions: background CMO ~ discretised exponential (scale 30 DN), target
// ~ discretised Gaussian (mean 70, sigma 25); 2e6 samples of each. Where a true
// probability is >= 2e-3 its estimate is within 5 %, and where both are the trained ratio
// is within 10 % of the true one (statistical error there <= 2.3 % per histogram, 1 sigma;
// smoothing bias < 0.5 %). Every bin is > 0 and finite.
TEST(LikelihoodTrainerTest, RecoversKnownHistograms) {
  Bins p_bg{}, p_t{};
  double zb = 0, zt = 0;
  for (int y = 0; y < 256; ++y) {
    p_bg[y] = std::exp(-y / 30.0);
    p_t[y] = std::exp(-0.5 * std::pow((y - 70.0) / 25.0, 2));
    zb += p_bg[y];
    zt += p_t[y];
  }
  for (int y = 0; y < 256; ++y) {
    p_bg[y] /= zb;
    p_t[y] /= zt;
  }
  auto cdf_of = [](const Bins& p) {
    Bins c;
    double run = 0;
    for (int y = 0; y < 256; ++y) c[y] = (run += p[y]);
    return c;
  };
  const Bins cdf_bg = cdf_of(p_bg), cdf_t = cdf_of(p_t);
  auto sample = [](const Bins& cdf, Rng& rng) {
    const auto it = std::upper_bound(cdf.begin(), cdf.end() - 1, rng.Uniform());
    return static_cast<uint8_t>(it - cdf.begin());
  };
  Rng rng(2024);
  LikelihoodTrainer trainer;
  for (int i = 0; i < 2000000; ++i) trainer.AddSample(sample(cdf_bg, rng), false);
  for (int i = 0; i < 2000000; ++i) trainer.AddSample(sample(cdf_t, rng), true);
  const LikelihoodTable table = trainer.Build();
  const Bins est_bg = trainer.BackgroundProbabilities(), est_t = trainer.TargetProbabilities();
  int checked = 0;
  for (int y = 0; y < 256; ++y) {
    EXPECT_TRUE(std::isfinite(table.ratio(y)) && table.ratio(y) > 0) << y;
    if (p_bg[y] >= 2e-3) {
      EXPECT_NEAR(est_bg[y] / p_bg[y], 1.0, 0.05) << y;
    }
    if (p_t[y] >= 2e-3) {
      EXPECT_NEAR(est_t[y] / p_t[y], 1.0, 0.05) << y;
    }
    if (p_bg[y] >= 2e-3 && p_t[y] >= 2e-3) {
      EXPECT_NEAR(table.ratio(y) / (p_t[y] / p_bg[y]), 1.0, 0.10) << y;
      ++checked;
    }
  }
  EXPECT_GE(checked, 30);
}

TEST(LikelihoodTrainerTest, CountsMaskedPixelsAndSmoothsEmptyBins) {
  Image8 cmo(4, 3, 2), mask(4, 3, 0);
  cmo.at(1, 2) = 50;
  mask.at(1, 2) = 255;
  LikelihoodTrainer trainer;
  trainer.Add(cmo, mask);
  EXPECT_EQ(trainer.target_counts()[50], 1);
  EXPECT_EQ(trainer.background_counts()[2], 11);
  EXPECT_THROW(trainer.Add(cmo, Image8(3, 4)), Error);
  // No data at all: both estimates are the flat prior, every ratio 1.
  const LikelihoodTable flat = LikelihoodTrainer().Build();
  for (int y = 0; y < 256; ++y) EXPECT_NEAR(flat.ratio(y), 1.0, 1e-12);
  const LikelihoodTable trained =
      TrainLikelihood(std::vector<Image8>{cmo}, std::vector<Image8>{mask});
  for (int y = 0; y < 256; ++y) EXPECT_GT(trained.ratio(y), 0);
  EXPECT_GT(trained.ratio(50), trained.ratio(2));
  EXPECT_THROW(TrainLikelihood({cmo}, {}), Error);
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("daasim_likelihood_" + name)).string();
}

TEST(LikelihoodTableTest, SaveLoadRoundTripIsExact) {
  const LikelihoodTable t = LikelihoodTable::Default();
  const std::string path = TempPath("roundtrip.csv");
  t.Save(path);
  EXPECT_EQ(LikelihoodTable::Load(path), t);
  std::ifstream in(path);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "cmo_value,ratio");
  std::filesystem::remove(path);
  // Comments, blank lines, CRLF and any row order are accepted.
  std::ostringstream csv;
  csv << "# trained on ...\r\ncmo_value,ratio\r\n\r\n";
  for (int y = 255; y >= 0; --y) csv << y << "," << (y + 1) * 0.5 << "\r\n";
  std::istringstream s(csv.str());
  const LikelihoodTable u = LikelihoodTable::Load(s, "mem.csv");
  EXPECT_EQ(u.ratio(0), 0.5);
  EXPECT_EQ(u.ratio(255), 128);
}

// A valid table with one line replaced (line numbers count from 1; line 1 is the header).
std::string TableWith(int replace_line, const std::string& text, bool drop_line = false) {
  std::ostringstream out;
  int line = 1;
  auto emit = [&](const std::string& l) {
    if (line == replace_line) {
      if (!drop_line) out << text << "\n";
    } else {
      out << l << "\n";
    }
    ++line;
  };
  emit("cmo_value,ratio");
  for (int y = 0; y < 256; ++y) emit(std::to_string(y) + ",1.5");
  return out.str();
}

void ExpectLoadError(const std::string& csv, const std::string& where,
                     const std::string& value_part, const std::string& what_part) {
  std::istringstream in(csv);
  try {
    LikelihoodTable::Load(in, "bad.csv");
    FAIL() << "accepted; expected error at " << where;
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), where) << e.what();
    EXPECT_NE(e.value().find(value_part), std::string::npos) << e.what();
    EXPECT_NE(e.problem().find(what_part), std::string::npos) << e.what();
  }
}

TEST(LikelihoodTableTest, LoadRejectsEachBadFileWithFileLineAndValue) {
  ExpectLoadError("", "bad.csv:1", "empty", "header");
  ExpectLoadError(TableWith(1, "value,ratio"), "bad.csv:1", "value,ratio", "header");
  ExpectLoadError(TableWith(12, "10,abc"), "bad.csv:12", "abc", "number");
  ExpectLoadError(TableWith(12, "10,nan"), "bad.csv:12", "nan", "finite");
  ExpectLoadError(TableWith(12, "10,inf"), "bad.csv:12", "inf", "finite");
  ExpectLoadError(TableWith(12, "10,0"), "bad.csv:12", "0", "> 0");
  ExpectLoadError(TableWith(12, "10,-2.5"), "bad.csv:12", "-2.5", "> 0");
  ExpectLoadError(TableWith(12, "10,"), "bad.csv:12", "", "number");
  ExpectLoadError(TableWith(12, "ten,1.0"), "bad.csv:12", "ten", "integer");
  ExpectLoadError(TableWith(12, "256,1.0"), "bad.csv:12", "256", "0..255");
  ExpectLoadError(TableWith(12, "-1,1.0"), "bad.csv:12", "-1", "0..255");
  ExpectLoadError(TableWith(12, "10.5,1.0"), "bad.csv:12", "10.5", "integer");
  ExpectLoadError(TableWith(12, "9,1.0"), "bad.csv:12", "9", "repeated");
  ExpectLoadError(TableWith(12, "10,1.0,3"), "bad.csv:12", "10,1.0,3", "two columns");
  ExpectLoadError(TableWith(12, "10 1.0"), "bad.csv:12", "10 1.0", "two columns");
  // Bin 10 missing: reported at the last line read, naming the bin.
  ExpectLoadError(TableWith(12, "", true), "bad.csv:256", "cmo_value 10", "misses a bin");
  try {
    LikelihoodTable::Load(TempPath("does_not_exist.csv"));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(e.where().find("does_not_exist.csv"), std::string::npos);
  }
}

}  // namespace
}  // namespace daasim::detector
