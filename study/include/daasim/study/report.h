#pragma once
// The statistics and tables of `daasim report`: the paper's Table I/II shape by jitter
// condition and outcome, the rule of thumb as a confusion matrix, detection-range
// distributions per part, each split by the P_T definition when the sweep varies it.

#include <string>
#include <utility>
#include <vector>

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

// The rule of thumb (eq. 14) over the rows of one algorithm: success predicted when
// ΔDSNR_x > 0.5 ΔDSNR_0, ΔDSNR_0 the low-jitter mean, against "tracked in >= 50% of the
// in-view frames", over the rows of the other conditions.
struct RuleOfThumbTable {
  int low_runs = 0;  // 0: no ΔDSNR_0, no table
  double delta_dsnr_0_db = 0;
  int tp = 0, fp = 0, fn = 0, tn = 0;  // predicted success/failure x tracked/not
};
RuleOfThumbTable RuleOfThumb(const ReportRows& r, int algorithm);

std::string JitterTables(const ReportRows& r);  // empty when the rows have no condition
std::string GeometryTables(const ReportRows& r);

// Rows grouped by eval.target_value ({value, rows}), or one group with an empty value when
// the sweep does not vary it (or all rows share one value).
std::vector<std::pair<std::string, ReportRows>> ByTargetValue(const ReportRows& r);

struct Report {
  std::string name;
  std::string text;  // the tables, as printed
  ReportRows ok;     // unset eval.target_value filled with the default
  bool jitter_section = false, geometry_section = false;
};
// The report of a sweep folder read by ReadSweepResults. Throws daasim::Error when it has
// no results yet.
Report MakeReport(const SweepResults& results);

// The ok rows as a results.csv for the plotting script.
std::string RowsCsv(const ReportRows& r);
// The self-contained HTML page: the text and the PNGs embedded as base64.
std::string ReportHtml(const std::string& name, const std::string& text,
                       const std::vector<std::string>& pngs);
std::string Base64(const std::string& bytes);

}  // namespace daasim::study
