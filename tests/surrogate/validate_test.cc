#include "daasim/surrogate/validate.h"

#include <gtest/gtest.h>

#include "daasim/core/error.h"
#include "daasim/surrogate/fit.h"
#include "synthetic_runs.h"

namespace daasim::surrogate {
namespace {

using testing::SyntheticOptions;
using testing::SyntheticRuns;
using testing::TrueModel;

int First(std::initializer_list<int> bits, int m, int n) {
  std::vector<bool> v(bits.begin(), bits.end());
  std::unique_ptr<bool[]> b(new bool[v.size()]);
  for (size_t i = 0; i < v.size(); ++i) b[i] = v[i];
  return FirstDetectionIndex({b.get(), v.size()}, DetectionRule{m, n});
}

TEST(FirstDetectionIndexTest, MConsecutiveAndMOfN) {
  EXPECT_EQ(First({0, 1, 1, 0, 1, 1, 1, 0}, 3, 3), 4);
  EXPECT_EQ(First({0, 1, 1, 0, 1, 1, 1, 0}, 3, 4), 1);  // frames 1..4 hold 3
  EXPECT_EQ(First({0, 1, 0, 0, 1, 0, 1, 0}, 2, 3), 4);  // 1 and 4 are 4 apart
  EXPECT_EQ(First({0, 0, 1}, 1, 1), 2);
  EXPECT_EQ(First({1, 1, 0, 1}, 3, 3), -1);
  EXPECT_EQ(First({}, 1, 1), -1);
  EXPECT_THROW((DetectionRule{0, 1}.Validate()), Error);
  EXPECT_THROW((DetectionRule{3, 2}.Validate()), Error);
}

struct Data {
  std::vector<FrameObservation> train, held_out;
};
const Data& TrainAndHeldOut() {
  static const Data d = [] {
    SyntheticOptions opt;
    opt.runs = 300;
    Data d;
    d.train = SyntheticRuns(TrueModel(), opt, 101);
    opt.runs = 200;
    opt.first_run_id = 1000;
    d.held_out = SyntheticRuns(TrueModel(), opt, 202);
    return d;
  }();
  return d;
}

TEST(ValidateSensorModelTest, ModelFittedOnTheTrueProcessCoversHeldOutRuns) {
  const Data& d = TrainAndHeldOut();
  const SensorModel fit = FitSensorModel(d.train, {});
  const ValidationReport r = ValidateSensorModel(fit, d.held_out, 400, 7);
  ASSERT_EQ(r.runs.size(), 200u);
  EXPECT_GT(r.runs_both_detected, 150);
  // The nominal 10-90 % interval covers 80 % of runs; 200 runs give a binomial sd of 2.8 %.
  EXPECT_GE(r.coverage_10_90, 0.70);
  EXPECT_LE(r.coverage_10_90, 0.90);
  EXPECT_LT(r.mean_abs_range_error_pct, 25);
  EXPECT_GT(r.frames_scored, 50000);
  // The truth scores the same as the fit, to sampling error.
  const ValidationReport truth = ValidateSensorModel(TrueModel(), d.held_out, 400, 7);
  EXPECT_NEAR(r.brier, truth.brier, 0.002);
  EXPECT_NEAR(r.log_loss, truth.log_loss, 0.005);
  for (const RunValidation& v : r.runs) {
    EXPECT_GE(v.pit, 0);
    EXPECT_LE(v.pit, 1);
    if (v.predicted_median_detected) {
      // p10 is the earlier detection: at least the median's range on an approach.
      EXPECT_GE(v.predicted_p10_range_m, v.predicted_median_range_m);
    }
  }
  RecordProperty("coverage", std::to_string(r.coverage_10_90));
  RecordProperty("mae_pct", std::to_string(r.mean_abs_range_error_pct));
  std::printf("fit: coverage %.3f  MAE %.1f %%  Brier %.4f  log loss %.4f  both %d  disagree %d\n",
              r.coverage_10_90, r.mean_abs_range_error_pct, r.brier, r.log_loss,
              r.runs_both_detected, r.runs_detection_disagree);
}

TEST(ValidateSensorModelTest, AWrongModelIsDetected) {
  const Data& d = TrainAndHeldOut();
  const SensorModel fit = FitSensorModel(d.train, {});
  SensorModel wrong = fit;
  wrong.declaration.intercept += 1.5;  // a detector that declares ~4.5x as readily (odds)
  const ValidationReport good = ValidateSensorModel(fit, d.held_out, 400, 7);
  const ValidationReport bad = ValidateSensorModel(wrong, d.held_out, 400, 7);
  std::printf("wrong: coverage %.3f  MAE %.1f %%  Brier %.4f  log loss %.4f\n", bad.coverage_10_90,
              bad.mean_abs_range_error_pct, bad.brier, bad.log_loss);
  EXPECT_LT(bad.coverage_10_90, 0.5);
  EXPECT_GT(bad.mean_abs_range_error_pct, 1.8 * good.mean_abs_range_error_pct);
  EXPECT_GT(bad.log_loss, good.log_loss);
  EXPECT_GT(bad.brier, good.brier);
}

TEST(ValidateSensorModelTest, SameSeedSameReportAndBadArguments) {
  SyntheticOptions opt;
  opt.runs = 10;
  const auto rows = SyntheticRuns(TrueModel(), opt, 3);
  const ValidationReport a = ValidateSensorModel(TrueModel(), rows, 50, 1);
  const ValidationReport b = ValidateSensorModel(TrueModel(), rows, 50, 1);
  ASSERT_EQ(a.runs.size(), b.runs.size());
  for (size_t i = 0; i < a.runs.size(); ++i) EXPECT_EQ(a.runs[i].pit, b.runs[i].pit);
  EXPECT_THROW(ValidateSensorModel(TrueModel(), rows, 0, 1), Error);
  EXPECT_THROW(ValidateSensorModel(TrueModel(), rows, 10, 1, DetectionRule{4, 3}), Error);
  auto bad = rows;
  bad[3].range_m = -1;
  EXPECT_THROW(ValidateSensorModel(TrueModel(), bad, 10, 1), Error);
}

}  // namespace
}  // namespace daasim::surrogate
