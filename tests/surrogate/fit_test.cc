#include "daasim/surrogate/fit.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "daasim/core/error.h"
#include "synthetic_runs.h"

namespace daasim::surrogate {
namespace {

using testing::SyntheticOptions;
using testing::SyntheticRuns;
using testing::TrueModel;

const DeclarationTerm& TermOf(const SensorModel& m, Feature f) {
  const auto it = std::find_if(m.declaration.terms.begin(), m.declaration.terms.end(),
                               [&](const DeclarationTerm& t) { return t.feature == f; });
  EXPECT_NE(it, m.declaration.terms.end());
  return *it;
}

// Fitted once for the tests below: 400 runs x 300 frames from the known model.
const SensorModel& FittedOnTruth() {
  static const SensorModel m = [] {
    SyntheticOptions opt;
    opt.runs = 400;
    opt.outlier_fraction = 0.02;
    const auto rows = SyntheticRuns(TrueModel(), opt, 11);
    SensorModelConfig config;
    config.size_bin_edges_px = TrueModel().bearing.size_bin_edges_px;
    return FitSensorModel(rows, config);
  }();
  return m;
}

TEST(FitSensorModelTest, RecoversTheDeclarationCoefficientsWithinTheirStandardErrors) {
  const SensorModel truth = TrueModel();
  const SensorModel& fit = FittedOnTruth();
  EXPECT_TRUE(fit.diagnostics.converged);
  EXPECT_LT(fit.diagnostics.iterations, 20);
  EXPECT_GT(fit.diagnostics.n, 100000);
  EXPECT_GT(fit.diagnostics.log_likelihood, fit.diagnostics.null_log_likelihood);
  ASSERT_EQ(fit.declaration.terms.size(), truth.declaration.terms.size());
  EXPECT_NEAR(fit.declaration.intercept, truth.declaration.intercept,
              4 * fit.declaration.intercept_standard_error);
  for (const DeclarationTerm& t : truth.declaration.terms) {
    const DeclarationTerm& f = TermOf(fit, t.feature);
    SCOPED_TRACE(std::string(FeatureName(t.feature)));
    EXPECT_TRUE(f.fitted);
    // 4 standard errors, and the standard error small enough that this says something.
    EXPECT_NEAR(f.coefficient, t.coefficient, 4 * f.standard_error);
    EXPECT_LT(f.standard_error, 0.15 * std::abs(t.coefficient));
    EXPECT_GT(f.standard_error, 0);
  }
}

TEST(FitSensorModelTest, CalibrationTableMatchesTheObservedRates) {
  const FitDiagnostics& d = FittedOnTruth().diagnostics;
  ASSERT_EQ(d.calibration.size(), 10u);
  int64_t n = 0;
  for (size_t i = 0; i < d.calibration.size(); ++i) {
    const CalibrationBin& c = d.calibration[i];
    n += c.n;
    const double p = c.mean_predicted;
    EXPECT_NEAR(c.observed_rate, p, 4 * std::sqrt(p * (1 - p) / c.n) + 0.005) << "decile " << i;
    if (i > 0) {
      EXPECT_GE(p, d.calibration[i - 1].mean_predicted);
    }
  }
  EXPECT_EQ(n, d.n);
}

TEST(FitSensorModelTest, RecoversBearingSigmaWithin10PercentDespiteOutliers) {
  const SensorModel truth = TrueModel();
  const SensorModel& fit = FittedOnTruth();
  ASSERT_EQ(fit.bearing.bins.size(), truth.bearing.bins.size());
  for (size_t i = 0; i < truth.bearing.bins.size(); ++i) {
    const BearingBin& t = truth.bearing.bins[i];
    const BearingBin& f = fit.bearing.bins[i];
    SCOPED_TRACE("bin " + std::to_string(i));
    ASSERT_FALSE(f.pooled);
    EXPECT_GT(f.n, 300);
    EXPECT_NEAR(f.sigma_u_px, t.sigma_u_px, 0.1 * t.sigma_u_px);
    EXPECT_NEAR(f.sigma_v_px, t.sigma_v_px, 0.1 * t.sigma_v_px);
    EXPECT_NEAR(f.bias_u_px, t.bias_u_px, 0.1 * t.sigma_u_px);
    EXPECT_NEAR(f.bias_v_px, t.bias_v_px, 0.1 * t.sigma_v_px);
  }
}

TEST(FitSensorModelTest, RecoversFalseDeclarationRatesByBackground) {
  const SensorModel truth = TrueModel();
  const SensorModel& fit = FittedOnTruth();
  for (const auto& [t, f] :
       {std::pair{truth.false_declaration.above_horizon, fit.false_declaration.above_horizon},
        std::pair{truth.false_declaration.below_horizon, fit.false_declaration.below_horizon}}) {
    ASSERT_GT(f.frames, 10000);
    EXPECT_NEAR(f.rate, t.rate, 4 * std::sqrt(t.rate * (1 - t.rate) / f.frames));
    EXPECT_DOUBLE_EQ(f.rate, static_cast<double>(f.declarations) / f.frames);
  }
}

TEST(FitSensorModelTest, RowOrderDoesNotMatter) {
  SyntheticOptions opt;
  opt.runs = 30;
  auto rows = SyntheticRuns(TrueModel(), opt, 5);
  const SensorModel a = FitSensorModel(rows, SensorModelConfig{});
  std::reverse(rows.begin(), rows.end());
  const SensorModel b = FitSensorModel(rows, SensorModelConfig{});
  EXPECT_NEAR(a.declaration.intercept, b.declaration.intercept, 1e-9);
  for (size_t i = 0; i < a.declaration.terms.size(); ++i) {
    EXPECT_NEAR(a.declaration.terms[i].coefficient, b.declaration.terms[i].coefficient, 1e-9);
  }
  EXPECT_EQ(a.diagnostics.n, b.diagnostics.n);
}

TEST(FitSensorModelTest, TheMarkovTermSeesThePreviousFrameOfTheSameRunOnly) {
  // Two runs, interleaved: run 1 always declared, run 2 never. Within each run the
  // previous frame equals the current one, so prev_declared separates perfectly and gets
  // a large positive coefficient; mixing the runs' frames would make it uninformative.
  std::vector<FrameObservation> rows;
  for (int k = 0; k < 200; ++k) {
    for (int run = 1; run <= 2; ++run) {
      FrameObservation o;
      o.run_id = run;
      o.t_s = k;
      o.range_m = 1000;
      o.target_size_px = 5;
      o.declared = run == 1 && k > 0;
      rows.push_back(o);
    }
  }
  SensorModelConfig config;
  config.features = {Feature::kPrevDeclared};
  const SensorModel m = FitSensorModel(rows, config);
  EXPECT_TRUE(m.diagnostics.converged);
  EXPECT_GT(TermOf(m, Feature::kPrevDeclared).coefficient, 5);
  EXPECT_GT(DeclarationProbability(m, FeaturesOf(rows[0]), true), 0.95);
  EXPECT_LT(DeclarationProbability(m, FeaturesOf(rows[0]), false), 0.05);
}

std::vector<FrameObservation> Rows(int n, const auto& declared) {
  std::vector<FrameObservation> rows;
  for (int i = 0; i < n; ++i) {
    FrameObservation o;
    o.run_id = i / 50;
    o.t_s = i % 50;
    o.range_m = 500 + 10 * i;
    o.target_size_px = 3000.0 / o.range_m;
    o.jitter_px = 0.5 + (i % 7) * 0.1;
    o.declared = declared(i, o);
    rows.push_back(o);
  }
  return rows;
}

TEST(FitSensorModelTest, SeparableDataConvergesThanksToL2) {
  // Declared exactly when range < 2500 m: the unpenalised MLE is at infinity.
  const auto rows = Rows(400, [](int, const FrameObservation& o) { return o.range_m < 2500; });
  SensorModelConfig config;
  config.features = {Feature::kLogRange, Feature::kJitter};
  const SensorModel m = FitSensorModel(rows, config);
  EXPECT_TRUE(m.diagnostics.converged);
  EXPECT_TRUE(std::isfinite(m.declaration.intercept));
  EXPECT_LT(TermOf(m, Feature::kLogRange).coefficient, -1);
  EXPECT_GT(DeclarationProbability(m, FeaturesOf(rows.front()), false), 0.9);
  EXPECT_LT(DeclarationProbability(m, FeaturesOf(rows.back()), false), 0.1);

  // Without the penalty the iteration runs off and says so.
  config.l2 = 0;
  config.l2_intercept = 0;
  config.max_iterations = 60;
  const SensorModel unpenalised = FitSensorModel(rows, config);
  EXPECT_FALSE(unpenalised.diagnostics.converged);
  EXPECT_EQ(unpenalised.diagnostics.iterations, 60);
  EXPECT_TRUE(ParseSensorModel(SensorModelToJson(unpenalised)) == unpenalised);
}

TEST(FitSensorModelTest, AllDeclaredAndNoneDeclaredConverge) {
  for (const bool value : {true, false}) {
    SCOPED_TRACE(value ? "all declared" : "none declared");
    const auto rows = Rows(300, [&](int, const FrameObservation&) { return value; });
    const SensorModel m = FitSensorModel(rows, SensorModelConfig{});
    EXPECT_TRUE(m.diagnostics.converged);
    const double p = DeclarationProbability(m, FeaturesOf(rows[10]), value);
    EXPECT_TRUE(value ? p > 0.99 : p < 0.01) << p;
    // No declarations: bearing bins empty, sampled errors are zero, not NaN.
    if (!value) {
      EXPECT_EQ(m.bearing.pooled.n, 0);
      Rng rng(1);
      EXPECT_TRUE(SampleBearingErrorPx(m, FeaturesOf(rows[0]), rng).allFinite());
    }
  }
}

TEST(FitSensorModelTest, ConstantFeatureIsNotFittedAndOutOfViewRowsAreLeftOut) {
  auto rows = Rows(300, [](int i, const FrameObservation& o) {
    return (i * 7919) % 1000 < o.target_size_px * 300;
  });
  for (size_t i = 0; i < rows.size(); i += 3) rows[i].in_view = false;
  const SensorModel m = FitSensorModel(rows, SensorModelConfig{});  // contrast all 0
  const DeclarationTerm& c = TermOf(m, Feature::kContrast);
  EXPECT_FALSE(c.fitted);
  EXPECT_EQ(c.coefficient, 0);
  EXPECT_TRUE(TermOf(m, Feature::kLogSize).fitted);
  EXPECT_EQ(m.diagnostics.n, 200);
  FrameFeatures out = FeaturesOf(rows[0]);
  EXPECT_FALSE(out.in_view);
  EXPECT_EQ(DeclarationProbability(m, out, true), 0.0);
}

TEST(FitSensorModelTest, BinsWithFewDeclarationsTakeThePooledFigures) {
  SyntheticOptions opt;
  opt.runs = 40;
  const auto rows = SyntheticRuns(TrueModel(), opt, 3);
  SensorModelConfig config;
  config.size_bin_edges_px = {2.0, 1000.0};  // nothing is >= 1000 px
  const SensorModel m = FitSensorModel(rows, config);
  ASSERT_EQ(m.bearing.bins.size(), 3u);
  EXPECT_FALSE(m.bearing.bins[1].pooled);
  EXPECT_TRUE(m.bearing.bins[2].pooled);
  EXPECT_EQ(m.bearing.bins[2].n, 0);
  EXPECT_EQ(m.bearing.bins[2].sigma_u_px, m.bearing.pooled.sigma_u_px);
}

TEST(FitSensorModelTest, BadConfigAndRowsNameTheField) {
  const auto expect_error = [](auto&& f, const std::string& where) {
    try {
      f();
      ADD_FAILURE() << "no error for " << where;
    } catch (const Error& e) {
      EXPECT_EQ(e.where(), where) << e.what();
    }
  };
  const auto rows = Rows(100, [](int i, const FrameObservation&) { return i % 2 == 0; });
  SensorModelConfig c;
  c.l2 = -1;
  expect_error([&] { c.Validate(); }, "SensorModelConfig.l2");
  c = {};
  c.features = {Feature::kJitter, Feature::kJitter};
  expect_error([&] { c.Validate(); }, "SensorModelConfig.features[1]");
  c = {};
  c.size_bin_edges_px = {5, 2};
  expect_error([&] { c.Validate(); }, "SensorModelConfig.size_bin_edges_px[1]");
  c = {};
  c.min_size_px = 0;
  expect_error([&] { FitSensorModel(rows, c); }, "SensorModelConfig.min_size_px");

  auto bad = rows;
  bad[7].range_m = 0;
  expect_error([&] { FitSensorModel(bad, {}); }, "observations[7].range_m");
  bad = rows;
  bad[8].jitter_px = NAN;
  expect_error([&] { FitSensorModel(bad, {}); }, "observations[8].jitter_px");
  bad = rows;
  bad[9].t_s = bad[8].t_s;  // same run, same time
  expect_error([&] { FitSensorModel(bad, {}); }, "observations[9].t_s");
  bad = rows;
  for (auto& o : bad) o.in_view = false;
  expect_error([&] { FitSensorModel(bad, {}); }, "observations");
  bad = rows;
  bad[4].bearing_error_u_px = INFINITY;  // row 4 is declared
  expect_error([&] { FitSensorModel(bad, {}); }, "observations[4].bearing_error_u_px");
}

TEST(SampleTest, SampledFrequenciesFollowTheModel) {
  const SensorModel m = TrueModel();
  const FrameFeatures x{1500, 6, true, true, 1.0, 20};
  Rng rng(9);
  const int n = 200000;
  for (const bool prev : {false, true}) {
    const double p = DeclarationProbability(m, x, prev);
    int hits = 0;
    for (int i = 0; i < n; ++i) hits += SampleDeclaration(m, x, prev, rng) ? 1 : 0;
    EXPECT_NEAR(hits / double(n), p, 4 * std::sqrt(p * (1 - p) / n));
  }
  int false_hits = 0;
  double su = 0, su2 = 0;
  for (int i = 0; i < n; ++i) {
    false_hits += SampleFalseDeclaration(m, x, rng) ? 1 : 0;
    const Eigen::Vector2d e = SampleBearingErrorPx(m, x, rng);  // size 6: bin [4, 8)
    su += e.x();
    su2 += e.x() * e.x();
  }
  EXPECT_NEAR(false_hits / double(n), 0.02, 4 * std::sqrt(0.02 * 0.98 / n));
  const double mean = su / n, sd = std::sqrt(su2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.1, 0.01);
  EXPECT_NEAR(sd, 0.6, 0.01);
  FrameFeatures hidden = x;
  hidden.in_view = false;
  for (int i = 0; i < 100; ++i) EXPECT_FALSE(SampleDeclaration(m, hidden, true, rng));
}

}  // namespace
}  // namespace daasim::surrogate
