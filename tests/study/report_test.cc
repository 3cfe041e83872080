// The report's statistics: means with 95% intervals, quantiles, the grouping by jitter
// condition and by P_T definition, the rule-of-thumb confusion matrix.

#include "daasim/study/report.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <stdlib.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>

#include "daasim/core/error.h"
#include "daasim/scenarios/sweep.h"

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

// A study of one part "p" (the part of Row's rows) with the paper's figures.
const char* kPaperStudy = R"(name: s
description: A <study> & its "paper"
seed: 3
base: {max_frames: 5}
parts:
  - name: p
    grid:
      jitter.level: [low, moderate, extreme]
    paper:
      - source: Table I
        rows:
          - {jitter.level: low, outcome: success, hmm_mean_delta_dsnr_db: 32.13}
          - {jitter.level: moderate, outcome: failure, note: fail periods,
             hmm_mean_delta_dsnr_db: -96.71, hmm_mean_tdsnr_db: -58.61}
          - {jitter.level: extreme, outcome: failure, viterbi_mean_delta_dsnr_db: 0.4}
      - source: Table III
        rows:
          - {hmm_detection_range_m: 412}
)";

scenarios::SweepSpec PaperStudy() {
  return scenarios::LoadSweepString(kPaperStudy, "study.yaml", ".");
}

TEST(ReportTest, PaperFiguresStandBesideTheLinesTheySelect) {
  const ReportRows r{kSchema,
                     {Row("low", "", 8, 1), Row("low", "", 12, 1), Row("moderate", "", 4, 1),
                      Row("extreme", "", 1, 0), Row("custom", "3", 2, 1)}};
  const scenarios::SweepSpec spec = PaperStudy();
  const JitterSection js = MakeJitterSection(r, &spec);
  ASSERT_EQ(js.algorithms.size(), 1u) << "the Viterbi filter did not run";
  const auto& lines = js.algorithms[0].lines;
  auto line = [&](const std::string& c, bool ok) -> const JitterLine& {
    for (const auto& l : lines) {
      if (l.condition == c && l.success == ok) return l;
    }
    ADD_FAILURE() << "no line " << c << " " << ok;
    return lines[0];
  };
  ASSERT_EQ(lines.size(), 5u) << "low, moderate (ours), moderate (the paper's only), extreme, "
                                 "custom";
  ASSERT_TRUE(line("low", true).paper_delta_dsnr);
  EXPECT_DOUBLE_EQ(line("low", true).paper_delta_dsnr->value, 32.13);
  EXPECT_EQ(line("low", true).paper_delta_dsnr->source, "Table I");
  EXPECT_FALSE(line("low", true).paper_tdsnr) << "not given";
  EXPECT_FALSE(line("moderate", true).paper_delta_dsnr) << "the paper's row is a failure";
  const JitterLine& fail = line("moderate", false);
  EXPECT_EQ(fail.tdsnr.n, 0) << "none of our moderate runs failed";
  ASSERT_TRUE(fail.paper_tdsnr);
  EXPECT_DOUBLE_EQ(fail.paper_tdsnr->value, -58.61);
  EXPECT_EQ(fail.paper_delta_dsnr->note, "fail periods");
  EXPECT_FALSE(line("extreme", false).paper_delta_dsnr) << "an HMM line; the row is Viterbi's";
  EXPECT_FALSE(line("custom 3 px", true).paper_delta_dsnr);
  // The text stays the tables without the paper (no line for a paper figure alone).
  EXPECT_EQ(JitterText(js), JitterTables(r));
  EXPECT_THAT(JitterText(js), Not(HasSubstr("96.71")));

  // The detection table: the row without a key path covers the whole part.
  GeometrySection gs = MakeGeometrySection(r, &spec);
  ASSERT_EQ(gs.lines.size(), 1u);
  ASSERT_TRUE(gs.lines[0].paper_range);
  EXPECT_DOUBLE_EQ(gs.lines[0].paper_range->value, 412);
  EXPECT_EQ(GeometryText(gs), GeometryTables(r));
  EXPECT_FALSE(MakeGeometrySection(r, nullptr).lines[0].paper_range);
  // Rows of another part are not the paper's.
  ReportRows other = r;
  for (auto& row : other.rows) row.part = "q";
  EXPECT_FALSE(MakeJitterSection(other, &spec).algorithms[0].lines[0].paper_delta_dsnr);
  EXPECT_FALSE(MakeGeometrySection(other, &spec).lines[0].paper_range);
}

// A jitter study with a compensated part: the rows with a stabilization.method leave the
// jitter tables and get their own, with the rule of thumb's ΔDSNR_0 taken two ways.
TEST(ReportTest, CompensatedRowsGetTheStabilizationTablesAndTheirOwnRule) {
  const ResultsSchema schema({"jitter.level", "stabilization.method"});
  auto row = [](const std::string& level, const std::string& method, double delta, double tracking,
                std::optional<double> residual) {
    ResultRow r = Row(level, "", delta, tracking);
    r.part = method.empty() ? "levels" : "stabilization";
    r.values = {level, method};
    r.stabilization.residual_rms_px = residual;
    r.stabilization.no_estimate_fraction = method == "none" ? 1 : 0;
    return r;
  };
  const ReportRows r{
      schema,
      {row("low", "", 10, 1, 0.5), row("extreme", "", -5, 0, 6), row("low", "none", 12, 1, 0.5),
       row("low", "image", 8, 1, 0.25), row("extreme", "image", 5, 1, 1),
       row("extreme", "image", 1, 0, 3), row("extreme", "image", 2, 1, std::nullopt)}};
  // The jitter tables: the levels part's two rows only.
  const JitterSection js = MakeJitterSection(r, nullptr);
  ASSERT_EQ(js.algorithms.size(), 1u);
  ASSERT_EQ(js.algorithms[0].lines.size(), 2u);
  EXPECT_EQ(js.algorithms[0].lines[0].tdsnr.n, 1);
  EXPECT_EQ(js.algorithms[0].rule.low_runs, 1);
  EXPECT_DOUBLE_EQ(js.algorithms[0].rule.delta_dsnr_0_db, 10);
  EXPECT_EQ(js.algorithms[0].rule.tn, 1);
  EXPECT_EQ(RuleOfThumb(r, 0).tp + RuleOfThumb(r, 0).fp + RuleOfThumb(r, 0).fn, 0);

  const StabilizationSection ss = MakeStabilizationSection(r);
  EXPECT_FALSE(ss.by_part);
  ASSERT_EQ(ss.lines.size(), 3u);  // none low, image low, image extreme
  const StabilizationLine& ie = ss.lines[2];
  EXPECT_EQ(ie.method, "image");
  EXPECT_EQ(ie.condition, "extreme");
  EXPECT_EQ(ie.n, 3);
  EXPECT_EQ(ie.residual_rms_px.n, 2) << "the unmeasured run is left out";
  EXPECT_DOUBLE_EQ(ie.residual_rms_px.mean, 2);
  EXPECT_DOUBLE_EQ(ie.no_estimate_fraction.mean, 0);
  EXPECT_EQ(ie.tracked[0], 2);
  EXPECT_NEAR(ie.tracking[0].mean, 2.0 / 3, 1e-12);
  EXPECT_EQ(ie.tracking[1].n, 0) << "the Viterbi filter did not run";
  EXPECT_DOUBLE_EQ(ss.lines[0].no_estimate_fraction.mean, 1);
  // image: own ΔDSNR_0 = 8 (threshold 4): 5 tracked TP, 2 tracked FN, 1 not tracked TN;
  // uncompensated ΔDSNR_0 = (10 + 12) / 2 = 11 (threshold 5.5): all three predicted failure.
  ASSERT_EQ(ss.rules.size(), 1u) << "method none has no other-condition runs";
  const StabilizationRule& rule = ss.rules[0];
  EXPECT_EQ(rule.method, "image");
  EXPECT_EQ(rule.own.low_runs, 1);
  EXPECT_DOUBLE_EQ(rule.own.delta_dsnr_0_db, 8);
  EXPECT_EQ(rule.own.tp, 1);
  EXPECT_EQ(rule.own.fn, 1);
  EXPECT_EQ(rule.own.tn, 1);
  EXPECT_EQ(rule.own.fp, 0);
  EXPECT_EQ(rule.uncompensated.low_runs, 2);
  EXPECT_DOUBLE_EQ(rule.uncompensated.delta_dsnr_0_db, 11);
  EXPECT_EQ(rule.uncompensated.fn, 2);
  EXPECT_EQ(rule.uncompensated.tn, 1);
  EXPECT_EQ(rule.uncompensated.tp, 0);
  const std::string text = StabilizationText(ss);
  EXPECT_THAT(text, HasSubstr("66.7%"));
  EXPECT_THAT(text, HasSubstr("33.3%"));
  EXPECT_EQ(
      StabilizationText(MakeStabilizationSection(ReportRows{kSchema, {Row("low", "", 1, 1)}})), "")
      << "no method varied: no table";

  // The detection table: one line per part and method.
  const GeometrySection gs = MakeGeometrySection(r, nullptr);
  std::vector<std::string> labels;
  for (const auto& l : gs.lines) labels.push_back(GeometryLabel(l));
  EXPECT_EQ(labels,
            (std::vector<std::string>{"levels", "stabilization none", "stabilization image"}));
}

// The operational range (the fixed threshold in use held for 10 frames) is its own column
// of runs: a run can have a consistent detection and no operational one, never the reverse.
TEST(ReportTest, DetectionTablesGiveTheOperationalRangeBesideTheConsistentOne) {
  ReportRows r{kSchema, {}};
  const double consistent[] = {500, 560, 600}, operational[] = {480, 0, 540};
  for (int i = 0; i < 3; ++i) {
    ResultRow row = Row("low", "", 3, 0.3);
    row.algorithms[0]->detection_range_m = consistent[i];
    if (operational[i] > 0) row.algorithms[0]->operational_range_m = operational[i];
    r.rows.push_back(row);
  }
  const GeometrySection gs = MakeGeometrySection(r, nullptr);
  ASSERT_EQ(gs.lines.size(), 1u);
  EXPECT_EQ(gs.lines[0].ranges, (std::vector<double>{500, 560, 600}));
  EXPECT_EQ(gs.lines[0].operational_ranges, (std::vector<double>{480, 540}));
  const std::string text = GeometryText(gs);
  EXPECT_THAT(text, HasSubstr("Operational detection"));
  // 2 of 3 runs, min 480, median 510, max 540.
  EXPECT_THAT(text, HasSubstr("67%      480      510      540"));
}

// A further grid axis (here the sun's azimuth) splits each detection line by its value, so a
// sensitivity study is not read only pooled over the axis; the jitter level does not (its
// own tables split by it).
TEST(ReportTest, DetectionRangeIsSplitByAFurtherGridAxis) {
  const ResultsSchema schema({"scene.sun.azimuth_deg", "jitter.level"});
  ReportRows r{schema, {}};
  const struct {
    const char* azimuth;
    double range_m;  // 0: not detected
  } runs[] = {{"0", 400}, {"0", 420}, {"90", 500}, {"90", 0}};
  for (const auto& run : runs) {
    ResultRow row = Row("low", "", 3, 0.3);
    row.values = {run.azimuth, "low"};
    if (run.range_m > 0) row.algorithms[0]->detection_range_m = run.range_m;
    r.rows.push_back(row);
  }
  const GeometrySection gs = MakeGeometrySection(r, nullptr);
  ASSERT_EQ(gs.lines.size(), 1u);
  ASSERT_EQ(gs.axes.size(), 1u) << "one value of jitter.level, and it is not an axis here";
  const GeometryAxis& axis = gs.axes[0];
  EXPECT_EQ(axis.key, "scene.sun.azimuth_deg");
  EXPECT_EQ(axis.values, (std::vector<std::string>{"0", "90"}));
  ASSERT_EQ(axis.cells.size(), 1u);
  EXPECT_EQ(axis.cells[0][0].n, 2);
  EXPECT_EQ(axis.cells[0][0].ranges, (std::vector<double>{400, 420}));
  EXPECT_EQ(axis.cells[0][1].n, 2);
  EXPECT_EQ(axis.cells[0][1].ranges, (std::vector<double>{500}));
  const std::string text = GeometryText(gs);
  EXPECT_THAT(text, HasSubstr("Detection range by scene.sun.azimuth_deg"));
  EXPECT_THAT(text, HasSubstr("410 2/2"));
  EXPECT_THAT(text, HasSubstr("500 1/2"));

  // Two jitter levels: still no axis of its own.
  r.rows[0].values[1] = "extreme";
  EXPECT_EQ(MakeGeometrySection(r, nullptr).axes.size(), 1u);

  // With the sweep's spec only its grid keys are axes, not a random draw of the same
  // column; without it, not a key that takes a value in one row only (a random draw).
  const scenarios::SweepSpec grid = scenarios::LoadSweepString(
      "name: s\nparts:\n  - name: p\n    base: {}\n    grid: {scene.sun.azimuth_deg: [0, 90]}\n",
      "s.yaml");
  EXPECT_EQ(MakeGeometrySection(r, &grid).axes.size(), 1u);
  const scenarios::SweepSpec drawn = scenarios::LoadSweepString(
      "name: s\nparts:\n  - name: p\n    base: {}\n    random: {scene.sun.azimuth_deg: "
      "{uniform: [0, 360]}}\n",
      "s.yaml");
  EXPECT_TRUE(MakeGeometrySection(r, &drawn).axes.empty());
  for (size_t i = 0; i < r.rows.size(); ++i) r.rows[i].values[0] = std::to_string(17 * i);
  EXPECT_TRUE(MakeGeometrySection(r, nullptr).axes.empty()) << "every value once: a draw";

  // One azimuth only: nothing to split.
  for (ResultRow& row : r.rows) row.values[0] = "45";
  EXPECT_TRUE(MakeGeometrySection(r, nullptr).axes.empty());
}

TEST(ReportTest, ThePaperFiguresNameResultsColumns) {
  const std::string header = ResultsSchema({}).Header();
  for (const std::string& f : scenarios::kPaperFigures) {
    for (const char* a : kAlgorithms) {
      std::string column = ",";
      column.append(a).append("_").append(f).append(",");
      EXPECT_THAT(header, HasSubstr(column)) << f;
    }
  }
}

// A sweep folder as `daasim sweep` leaves it: sweep.yaml, the manifest, rows.
class StudyFolder {
 public:
  StudyFolder() {
    std::string t = (std::filesystem::temp_directory_path() / "daasim-report-XXXXXX").string();
    dir_ = ::mkdtemp(t.data());
    std::ofstream(dir_ + "/sweep.yaml") << kPaperStudy;
  }
  ~StudyFolder() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  SweepResults Results(const std::string& hash) const {
    SweepResults results;
    results.dir = dir_;
    results.manifest = {{"name", "s<1>"},
                        {"cases", 3},
                        {"sweep_file", dir_ + "/original.yaml"},
                        {"sweep_hash", hash}};
    results.schema = kSchema;
    results.header = kSchema.Header();
    results.rows[0] = Row("low", "", 8, 1);
    results.rows[1] = Row("moderate", "", 4, 1);
    ResultRow failed;
    failed.index = 2;
    failed.part = "p";
    failed.status = CaseStatus::kFailed;
    failed.error = "bad <thing>";
    failed.values = {"extreme", "", ""};
    results.rows[2] = failed;
    return results;
  }

 private:
  std::string dir_;
};

TEST(ReportTest, TheStudyDefinitionComesFromTheFoldersSweepFile) {
  const StudyFolder folder;
  const std::string hash = PaperStudy().Hash();
  const StudyDefinition d = LoadStudyDefinition(folder.Results(hash));
  ASSERT_TRUE(d.spec) << d.error;
  EXPECT_FALSE(d.changed);
  ASSERT_EQ(d.parts.size(), 1u);
  EXPECT_EQ(d.parts[0].cases, 3);
  EXPECT_EQ(d.parts[0].max_frames, 5);
  EXPECT_EQ(d.parts[0].target_value, "peak");
  EXPECT_THAT(d.parts[0].varied, testing::Contains("grid jitter.level: [low, moderate, extreme]"));
  EXPECT_THAT(d.parts[0].jitter, HasSubstr("level: low"));
  EXPECT_THAT(d.parts[0].jitter_model, HasSubstr("low: 0-1 px/frame; independent"));
  EXPECT_TRUE(LoadStudyDefinition(folder.Results("0123")).changed);
  SweepResults none;
  none.manifest = {{"name", "x"}};
  EXPECT_FALSE(LoadStudyDefinition(none).spec);
  EXPECT_THAT(LoadStudyDefinition(none).error, HasSubstr("no copy of the sweep file"));
}

int Count(const std::string& s, const std::string& what) {
  int n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(ReportTest, ThePageHasTablesThePapersColumnAndEscapedText) {
  const StudyFolder folder;
  const Report rep = MakeReport(folder.Results(PaperStudy().Hash()));
  const std::string html = ReportHtml(rep, {});
  EXPECT_THAT(html, HasSubstr("<title>daasim report s&lt;1&gt;</title>"));
  EXPECT_THAT(html, HasSubstr("A &lt;study&gt; &amp; its &quot;paper&quot;"));
  EXPECT_THAT(html, HasSubstr("failed: bad &lt;thing&gt;"));
  EXPECT_THAT(html, Not(HasSubstr("<thing>")));
  EXPECT_THAT(html, Not(HasSubstr("<study>")));
  // (The header cells, the study's definition and the captions: the Chromium test.)
  EXPECT_THAT(html, HasSubstr("<th>TDSNR [dB]</th><th>paper</th>"));
  EXPECT_THAT(html, HasSubstr("[1] paper: Table I<"));
  EXPECT_EQ(Count(html, "<table"), Count(html, "</table>"));
  EXPECT_EQ(Count(html, "<tr>"), Count(html, "</tr>"));
  EXPECT_GE(Count(html, "<caption>"), 3);
  EXPECT_THAT(html, HasSubstr("<pre>" + std::string("daasim report s&lt;1&gt;: 3 of 3 cases")));
  EXPECT_THAT(html, Not(HasSubstr("http"))) << "self-contained";
  // Without the study file: no paper column, and the page says why.
  SweepResults bare = folder.Results("");
  bare.dir = "";
  const std::string plain = ReportHtml(MakeReport(bare), {});
  EXPECT_THAT(plain, Not(HasSubstr("<th>paper</th>")));
  EXPECT_THAT(plain, HasSubstr("<th>TDSNR [dB]</th><th>FDSNR [dB]</th>"));
  EXPECT_THAT(plain, HasSubstr("definition is not available"));
  EXPECT_EQ(MakeReport(bare).text, rep.text) << "the text does not depend on the study file";
}

TEST(ReportTest, PaperMarksForThePlots) {
  const StudyFolder folder;
  const std::string csv = PaperMarksCsv(MakeReport(folder.Results(PaperStudy().Hash())));
  EXPECT_THAT(csv, HasSubstr("target_value,kind,label,algorithm,outcome,figure,value,source\n"));
  EXPECT_THAT(csv, HasSubstr(",jitter,low,hmm,success,mean_delta_dsnr_db,32.130000000000003,"
                             "Table I\n"));
  EXPECT_THAT(csv, HasSubstr(",jitter,moderate,hmm,failure,mean_delta_dsnr_db,-96.7"));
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

namespace daasim::study {
namespace {

ResultRow DaaRow(const std::string& part, double weight, bool nmac_un, bool nmac_eq,
                 std::optional<double> lead_nmac) {
  ResultRow r;
  r.part = part;
  r.values = {"0"};
  DaaFigures f;
  f.weight = weight;
  f.nmac_unequipped = nmac_un;
  f.nmac_equipped = nmac_eq;
  f.lowc_astm_unequipped = f.lowc_do365_unequipped = nmac_un;
  f.lowc_astm_equipped = f.lowc_do365_equipped = nmac_eq;
  if (lead_nmac) {
    f.alert_time_s = 10;
    f.alert_lead_nmac_s = lead_nmac;
  }
  r.daa = f;
  return r;
}

// The closed loop's table: the weighted risk ratio per part from the rows' paired
// outcomes, induced NMACs counted, missed alerts counted, the text naming each figure.
TEST(ReportTest, ClosedLoopTablesGiveTheWeightedRiskRatioPerPart) {
  ReportRows r{ResultsSchema({"encounter_model.sample"}, true), {}};
  // image: unequipped NMAC weight 2 + 1 + 1 = 4, equipped NMAC weight 1 (of the first
  // kind) + an induced one of weight 0.5: risk ratio 1.5 / 4.
  r.rows.push_back(DaaRow("image", 2, true, false, 12.0));
  r.rows.push_back(DaaRow("image", 1, true, true, 4.0));
  r.rows.push_back(DaaRow("image", 1, true, false, std::nullopt));
  r.rows.push_back(DaaRow("image", 0.5, false, true, std::nullopt));
  r.rows.push_back(DaaRow("image", 3, false, false, std::nullopt));
  r.rows.push_back(DaaRow("parametric", 1, true, true, std::nullopt));
  const DaaSection s = MakeDaaSection(r, 7);
  ASSERT_EQ(s.lines.size(), 2u);
  const DaaLine& image = s.lines[0];
  EXPECT_EQ(image.part, "image");
  EXPECT_EQ(image.n, 5);
  EXPECT_EQ(image.alerted, 2);
  ASSERT_TRUE(image.summary.nmac.value);
  EXPECT_DOUBLE_EQ(*image.summary.nmac.value, 1.5 / 4);
  EXPECT_EQ(image.summary.induced_nmac_count, 1);
  EXPECT_DOUBLE_EQ(*s.lines[1].summary.nmac.value, 1.0);
  const std::string text = DaaText(s);
  EXPECT_THAT(text, HasSubstr("image: 5 encounters"));
  EXPECT_THAT(text, HasSubstr("NMAC: 3 unequipped, 2 equipped (1 induced); risk ratio 0.375"));
  EXPECT_THAT(text, HasSubstr("alert lead before unequipped nmac: 2 alerted, 1 missed"));
  EXPECT_THAT(text, HasSubstr("loss of well clear (do365_noncoop)"));
  EXPECT_THAT(text, HasSubstr("tracker (medians)"));
}

TEST(ReportTest, PoissonIntervalsAreTheExactOnes) {
  // Garwood's interval: chi-square quantiles / 2 (tables: 0 -> [0, 3.689], 1 -> [0.0253,
  // 5.572], 10 -> [4.795, 18.39]).
  auto near = [](std::pair<double, double> ci, double lo, double hi) {
    EXPECT_NEAR(ci.first, lo, 5e-4 * (1 + lo));
    EXPECT_NEAR(ci.second, hi, 5e-4 * hi);
  };
  near(PoissonCi95(0), 0, 3.6889);
  near(PoissonCi95(1), 0.02532, 5.5716);
  near(PoissonCi95(10), 4.7954, 18.390);
  EXPECT_THROW(PoissonCi95(-1), Error);
}

// The clutter table: per part and algorithm, the pooled counts over the observed time.
TEST(ReportTest, ClutterTablePoolsCountsPerPartAndAlgorithm) {
  ReportRows r{ResultsSchema({"birds.count"}, false, true), {}};
  for (int i = 0; i < 4; ++i) {
    ResultRow row;
    row.index = i;
    row.part = i < 2 ? "clear" : "birds";
    row.values = {i < 2 ? "0" : "12"};
    row.frames = 150;
    row.observed_s = 10;
    AlgorithmFigures f;
    f.false_alarms = 6 + i;
    row.algorithms[1] = f;
    row.clutter[1] = ClutterFigures{10, 1, 5, i};  // above 1, below 5, birds i
    r.rows.push_back(row);
  }
  const ClutterSection s = MakeClutterSection(r);
  ASSERT_EQ(s.lines.size(), 2u);  // viterbi only, per part
  const ClutterLine& birds = s.lines[1];
  EXPECT_EQ(birds.part, "birds");
  EXPECT_EQ(birds.algorithm, 1);
  EXPECT_EQ(birds.n, 2);
  EXPECT_EQ(birds.observed_s, 20);
  EXPECT_EQ(birds.thresholds, std::vector<double>{10});
  EXPECT_EQ(birds.above.count, 2);
  EXPECT_EQ(birds.below.count, 10);
  EXPECT_EQ(birds.birds.count, 5);
  EXPECT_EQ(birds.total.count, 17);
  EXPECT_DOUBLE_EQ(birds.below.per_hour, 10 * 3600 / 20.0);
  EXPECT_NEAR(birds.below.high, PoissonCi95(10).second * 180, 1e-9);
  EXPECT_EQ(s.lines[0].birds.count, 1);
  const std::string text = ClutterText(s);
  EXPECT_THAT(text, HasSubstr("What clutter costs"));
  EXPECT_THAT(text, HasSubstr("1800 [863, 3310] (10)"));
  EXPECT_EQ(ClutterText(MakeClutterSection(ReportRows{ResultsSchema({}), {}})), "");
  // A key varied within a part splits its lines (birds off and on are not pooled).
  r.rows[1].values = {"6"};
  const ClutterSection split = MakeClutterSection(r);
  ASSERT_EQ(split.lines.size(), 3u);
  EXPECT_EQ(split.lines[0].condition, "birds.count=0");
  EXPECT_EQ(split.lines[1].condition, "birds.count=6");
  EXPECT_EQ(split.lines[1].birds.count, 1);
  EXPECT_EQ(split.lines[2].condition, "");
  EXPECT_THAT(ClutterText(split), HasSubstr("clear birds.count=6"));
}

}  // namespace
}  // namespace daasim::study
