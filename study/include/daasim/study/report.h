#pragma once
// The statistics and tables of `daasim report`: the paper's Table I/II shape by jitter
// condition and outcome, the rule of thumb as a confusion matrix, the stabilisation stage
// per method and jitter condition, detection-range distributions per part (and method),
// each split by the P_T definition when the sweep varies it.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "daasim/daa/risk_ratio.h"
#include "daasim/scenarios/sweep.h"
#include "daasim/study/results_log.h"

namespace daasim::study {

struct Stat {
  int n = 0;
  double mean = 0, ci = 0;  // ci: half-width of the normal 95% interval (0 for n < 2)
};
Stat MeanCi(const std::vector<double>& v);
// Linear interpolation between order statistics; v must not be empty.
double Quantile(std::vector<double> v, double q);

// The ok rows of one sweep with the schema they are read through.
struct ReportRows {
  ResultsSchema schema{{}};
  std::vector<ResultRow> rows;
};

// The jitter condition of a row: jitter.level, or "custom m px" for the magnitude sweep;
// empty when the sweep does not vary the level.
std::string Condition(const ResultsSchema& schema, const ResultRow& row);

// The compensation method of a row (stabilization.method); empty when its part does not
// vary it. The jitter tables and their rule of thumb take the rows without one only, so
// that a study's compensated runs are not pooled with its uncompensated levels.
std::string Method(const ResultsSchema& schema, const ResultRow& row);

// The rule of thumb (eq. 14) over the rows of one algorithm: success predicted when
// ΔDSNR_x > 0.5 ΔDSNR_0, ΔDSNR_0 the low-jitter mean, against "tracked in >= 50% of the
// in-view frames", over the rows of the other conditions (rows without a method only).
struct RuleOfThumbTable {
  int low_runs = 0;  // 0: no ΔDSNR_0, no table
  double delta_dsnr_0_db = 0;
  int tp = 0, fp = 0, fn = 0, tn = 0;  // predicted success/failure x tracked/not
};
RuleOfThumbTable RuleOfThumb(const ReportRows& r, int algorithm);

// A reference's figure beside one of ours (the study file's `paper` tables).
struct PaperFigure {
  double value = 0;
  std::string source, note;
};

// The jitter tables: per algorithm run, per condition and outcome, means with intervals.
struct JitterLine {
  std::string condition;
  bool success = false;
  Stat tdsnr, fdsnr, delta_dsnr;
  std::optional<PaperFigure> paper_tdsnr, paper_fdsnr, paper_delta_dsnr;
};
struct JitterAlgorithm {
  int algorithm = 0;
  std::vector<JitterLine> lines;
  RuleOfThumbTable rule;
};
struct JitterSection {
  std::vector<JitterAlgorithm> algorithms;  // empty when the rows have no condition
};
// `spec` (may be null): the study whose paper figures go beside ours.
JitterSection MakeJitterSection(const ReportRows& r, const scenarios::SweepSpec* spec);
std::string JitterText(const JitterSection& s);

// The stabilisation tables, for rows with a method: per method and jitter condition (the
// part where the rows have no jitter condition), the stage's figures and both algorithms'
// outcome; per method and algorithm the rule of thumb on the compensated runs.
struct StabilizationLine {
  std::string method, condition;
  int n = 0;
  Stat residual_rms_px, error_rms_px, no_estimate_fraction;  // over the runs that measured it
  Stat tracking[2], delta_dsnr[2];                           // per kAlgorithms entry
  int tracked[2] = {0, 0};                                   // runs tracked (>= 50%)
};
struct StabilizationRule {
  std::string method;
  int algorithm = 0;
  // ΔDSNR_0 from the method's own low-jitter runs, and from the uncompensated low-jitter
  // runs (no method, or method none); both over the method's runs of the other conditions.
  RuleOfThumbTable own, uncompensated;
};
struct StabilizationSection {
  bool by_part = false;  // the rows have no jitter condition: lines per part
  std::vector<StabilizationLine> lines;
  std::vector<StabilizationRule> rules;  // empty when no condition is "low"
};
StabilizationSection MakeStabilizationSection(const ReportRows& r);
std::string StabilizationText(const StabilizationSection& s);  // empty without lines

// The detection tables: per part (and method, where the sweep varies it) and algorithm,
// detection ranges and P(detected at >= R).
struct GeometryLine {
  std::string part;
  std::string method;  // stabilization.method; empty when not varied
  int algorithm = 0, n = 0, meets_12_5s = 0;
  std::vector<double> ranges;  // of the detected runs
  // The operational reading: the threshold in use (η, λ) is exceeded on 10 successive
  // frames, each declared on the target (docs/metrics.md); of the runs that did.
  std::vector<double> operational_ranges;
  std::vector<std::pair<double, double>> probability;  // R [m], P(detected at >= R)
  std::optional<PaperFigure> paper_range;
};
// The detection range split by a further key the sweep varies (not the method, P_T's
// definition or the jitter level: those have their own tables), so a sensitivity study
// reads off without pooling over its axis: per geometry line and value, the runs.
struct RangeByValue {
  int n = 0;
  std::vector<double> ranges;  // of the detected runs
};
struct GeometryAxis {
  std::string key;
  std::vector<std::string> values;               // in the order the cases first have them
  std::vector<std::vector<RangeByValue>> cells;  // [line of GeometrySection::lines][value]
};
struct GeometrySection {
  std::vector<GeometryLine> lines;
  std::vector<GeometryAxis> axes;  // keys with at least two values
};
// "part" or "part method": the line's label in the tables and the plots.
std::string GeometryLabel(const GeometryLine& l);
GeometrySection MakeGeometrySection(const ReportRows& r, const scenarios::SweepSpec* spec);
std::string GeometryText(const GeometrySection& s);

std::string JitterTables(const ReportRows& r);  // empty when the rows have no condition
std::string GeometryTables(const ReportRows& r);

// Rows grouped by eval.target_value ({value, rows}), or one group with an empty value when
// the sweep does not vary it (or all rows share one value).
std::vector<std::pair<std::string, ReportRows>> ByTargetValue(const ReportRows& r);

// What the study was, from the folder's copy of its sweep file (sweep.yaml, its base
// files found beside the original file that the manifest names).
struct StudyPart {
  std::string name, base;
  int first_case = 0, cases = 0, repetitions = 1;
  std::vector<std::string> varied;  // "grid jitter.level: [low, moderate]", one per key
  std::string target_value;         // eval.target_value of the part's first case
  std::string jitter;               // its jitter section, flow YAML
  std::string jitter_model;         // its band and model, in words
  int max_frames = 0;               // 0: the whole engagement
};
struct StudyDefinition {
  std::optional<scenarios::SweepSpec> spec;  // unset: `error` says why
  std::string error;
  bool changed = false;  // the files now differ from those the sweep ran (manifest hash)
  std::vector<StudyPart> parts;
};
StudyDefinition LoadStudyDefinition(const SweepResults& results);

// The closed loop's tables (sweeps whose cases fly it, ResultsSchema::daa): per part, the
// weighted risk ratio and loss-of-well-clear ratios with bootstrap CIs (daa/risk_ratio.h),
// the induced share, the alert lead times and the tracker's figures.
struct DaaLine {
  std::string part;
  int n = 0, alerted = 0, manoeuvred = 0;
  double mean_false_tracks = 0;
  std::optional<double> median_first_declaration_range_m, median_confirm_range_m;
  // The tracker beside RTCA SC-228's parametric EO/IR figures (bearing σ 1 mrad, rate σ
  // 1.4 mrad/s): medians over the encounters with a true track.
  std::optional<double> median_time_to_confirm_s, median_bearing_rms_mrad,
      median_bearing_rate_rms_mradps;
  double false_tracks_per_hour = 0;  // over the frames flown (frames / 15 Hz by default)
  daa::RiskRatioSummary summary;
  std::vector<daa::LeadTimeSummary> leads;
};
struct DaaSection {
  std::vector<DaaLine> lines;
};
DaaSection MakeDaaSection(const ReportRows& r, uint64_t bootstrap_seed, double frame_rate_hz = 15);
std::string DaaText(const DaaSection& s);

// The exact (Garwood) 95 % interval of a Poisson mean for an observed count k >= 0.
std::pair<double, double> PoissonCi95(int k);

// What clutter costs (sweeps with the clutter columns, ResultsSchema::clutter): per part,
// per combination of the keys varied within it, and algorithm, false alarms per hour at the
// operational thresholds in use, off birds above and below the visible horizon, on birds, and all
// of them; each a pooled count over the part's runs with its Poisson 95 % interval.
struct ClutterRate {
  int count = 0;
  double per_hour = 0, low = 0, high = 0;
};
struct ClutterLine {
  std::string part;
  // The values of the keys the part's rows vary, "key=value ..." (empty: none varies).
  std::string condition;
  int algorithm = 0, n = 0;
  double observed_s = 0;
  std::vector<double> thresholds;  // the distinct thresholds of the runs, ascending
  ClutterRate above, below, birds, total;
};
struct ClutterSection {
  std::vector<ClutterLine> lines;
};
ClutterSection MakeClutterSection(const ReportRows& r);
std::string ClutterText(const ClutterSection& s);  // empty without lines

// One block of the report: the rows of one P_T definition (value empty: not varied).
struct ReportGroup {
  std::string target_value;
  JitterSection jitter;
  StabilizationSection stabilization;
  std::optional<GeometrySection> geometry;
  std::optional<DaaSection> daa;
  std::optional<ClutterSection> clutter;
};

struct Report {
  std::string name, description, dir, sweep_file;
  std::string text;            // the tables, as printed
  ReportRows ok;               // unset eval.target_value filled with the default
  std::vector<ResultRow> all;  // every row read, failed ones included, by case index
  int cases = 0;
  bool jitter_section = false, stabilization_section = false, geometry_section = false,
       daa_section = false, clutter_section = false;
  StudyDefinition study;
  std::vector<ReportGroup> groups;
};
// The report of a sweep folder read by ReadSweepResults. Throws daasim::Error when it has
// no results yet.
Report MakeReport(const SweepResults& results);

// The ok rows as a results.csv for the plotting script.
std::string RowsCsv(const ReportRows& r);
// The paper's figures that the plots mark, as CSV: target_value (the group's, empty when
// not split), kind (jitter|geometry), label (the condition; the part, "part method" where
// the sweep varies stabilization.method), algorithm,
// outcome, figure, value, source.
std::string PaperMarksCsv(const Report& report);
// The closed loop's ratios for the plotting script, as CSV: part, metric (nmac or a
// well-clear volume's name), value, low, high (empty where undefined). Header only when the
// report has no closed-loop section.
std::string DaaRatiosCsv(const Report& report);
// The self-contained HTML page: the study's definition, the tables (the paper's figures
// beside ours), the PNGs embedded as base64 with captions, and the text report.
std::string ReportHtml(const Report& report, const std::vector<std::string>& pngs);
std::string Base64(const std::string& bytes);

}  // namespace daasim::study
