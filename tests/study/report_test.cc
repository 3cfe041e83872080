// The report's statistics: means with 95% intervals, quantiles, the grouping by jitter
// condition and by P_T definition, the rule-of-thumb confusion matrix.

#include "daasim/study/report.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "daasim/core/error.h"

namespace daasim::study {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

const ResultsSchema kSchema({"jitter.level", "jitter.max_px", "eval.target_value"});

// An ok row with the HMM's figures only.
ResultRow Row(const std::string& level, const std::string& max_px, double delta_db, double tracking,
              const std::string& target_value = "") {
  static int index = 0;
  ResultRow r;
  r.index = index++;
  r.part = "p";
  r.values = {level, max_px, target_value};
  r.frames = 10;
  AlgorithmFigures f;
  f.mean_delta_dsnr_db = delta_db;
  f.mean_tdsnr_db = delta_db + 1;
  f.mean_fdsnr_db = 1;
  f.tracking_fraction = tracking;
  r.algorithms[0] = f;
  return r;
}

TEST(ReportTest, MeanCiAndQuantile) {
  const Stat s = MeanCi({1, 2, 3, 4});
  EXPECT_EQ(s.n, 4);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_NEAR(s.ci, 1.96 * std::sqrt(5.0 / 3) / 2, 1e-12);
  EXPECT_EQ(MeanCi({7}).ci, 0);
  EXPECT_EQ(MeanCi({}).n, 0);
  EXPECT_DOUBLE_EQ(Quantile({4, 1, 3, 2}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Quantile({4, 1, 3, 2}, 0), 1);
  EXPECT_DOUBLE_EQ(Quantile({4, 1, 3, 2}, 1), 4);
}

TEST(ReportTest, ConditionIsTheLevelOrTheCustomMagnitude) {
  EXPECT_EQ(Condition(kSchema, Row("low", "", 0, 0)), "low");
  EXPECT_EQ(Condition(kSchema, Row("custom", "3", 0, 0)), "custom 3 px");
  EXPECT_EQ(Condition(ResultsSchema({}), ResultRow{}), "");
}

TEST(ReportTest, RuleOfThumbCountsPredictionsAgainstOutcomes) {
  // ΔDSNR_0 = 10 dB (mean of the low runs); success predicted above 5 dB.
  ReportRows r{kSchema,
               {Row("low", "", 8, 1), Row("low", "", 12, 1), Row("extreme", "", 6, 1),
                Row("extreme", "", 7, 0), Row("extreme", "", 2, 0), Row("moderate", "", 4, 1)}};
  const RuleOfThumbTable t = RuleOfThumb(r, 0);
  EXPECT_EQ(t.low_runs, 2);
  EXPECT_DOUBLE_EQ(t.delta_dsnr_0_db, 10);
  EXPECT_EQ(t.tp, 1);
  EXPECT_EQ(t.fp, 1);
  EXPECT_EQ(t.tn, 1);
  EXPECT_EQ(t.fn, 1);
  const std::string text = JitterTables(r);
  EXPECT_THAT(text, HasSubstr("dDSNR_0 = 10.00 dB, 2 low-jitter runs), 4 other runs"));
  EXPECT_THAT(text, HasSubstr("accuracy 50.0%"));
  EXPECT_THAT(text, Not(HasSubstr("nan")));
  EXPECT_THAT(text, Not(HasSubstr("viterbi"))) << "not run, not tabled";
  EXPECT_EQ(RuleOfThumb(ReportRows{kSchema, {Row("extreme", "", 1, 0)}}, 0).low_runs, 0);
}

TEST(ReportTest, GroupsByTargetValueOnlyWhenItVaries) {
  const ReportRows one{kSchema, {Row("low", "", 1, 1, "peak"), Row("low", "", 2, 1, "peak")}};
  ASSERT_EQ(ByTargetValue(one).size(), 1u);
  EXPECT_EQ(ByTargetValue(one)[0].first, "");
  const ReportRows two{
      kSchema,
      {Row("low", "", 1, 1, "mean"), Row("low", "", 2, 1, "peak"), Row("low", "", 3, 1, "mean")}};
  const auto groups = ByTargetValue(two);
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups[0].first, "mean");
  EXPECT_EQ(groups[0].second.rows.size(), 2u);
  EXPECT_EQ(groups[1].first, "peak");
}

TEST(ReportTest, MakeReportCountsFailedRowsByTheirStatus) {
  SweepResults results;
  results.manifest = {{"name", "s"}, {"cases", 3}};
  results.schema = kSchema;
  results.header = kSchema.Header();
  results.rows[0] = Row("low", "", 1, 1);
  ResultRow failed;
  failed.index = 1;
  failed.part = "ok";
  failed.status = CaseStatus::kFailed;
  failed.values = {"low", "", ""};
  results.rows[1] = failed;
  const Report rep = MakeReport(results);
  EXPECT_THAT(rep.text, HasSubstr("daasim report s: 2 of 3 cases (1 ok, 1 failed)"));
  EXPECT_EQ(rep.ok.rows[0].values[2], "peak") << "an unset eval.target_value is the default";
  EXPECT_THAT(RowsCsv(rep.ok), HasSubstr(",low,,peak,10,"));
  results.schema.reset();
  EXPECT_THROW(MakeReport(results), Error);
}

TEST(ReportTest, Base64) {
  EXPECT_EQ(Base64(""), "");
  EXPECT_EQ(Base64("f"), "Zg==");
  EXPECT_EQ(Base64("fo"), "Zm8=");
  EXPECT_EQ(Base64("foo"), "Zm9v");
  EXPECT_EQ(Base64("foobar"), "Zm9vYmFy");
}

}  // namespace
}  // namespace daasim::study
