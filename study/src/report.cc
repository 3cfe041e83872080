#include "daasim/study/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "daasim/core/error.h"
#include "daasim/eval/metrics.h"
#include "daasim/scenarios/scenario.h"
#include "daasim/study/results_row.h"

namespace daasim::study {
namespace fs = std::filesystem;
namespace {

constexpr const char* kTargetValueKey = "eval.target_value";
constexpr const char* kMethodKey = "stabilization.method";

std::string Fmt(const char* f, double a, double b = 0) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, a, b);
  return buf;
}

// A range quantile in whole metres, "-" for no detected run.
std::string QuantileText(const std::vector<double>& v, double p) {
  return v.empty() ? std::string("-") : Fmt("%.0f", Quantile(v, p));
}

// A varied value as a number (a sweep's values are YAML text).
std::optional<double> Number(const std::optional<std::string>& text) {
  if (!text || text->empty()) return std::nullopt;
  try {
    return std::stod(*text);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

const std::optional<AlgorithmFigures>& Algo(const ResultRow& r, int a) {
  return r.algorithms[static_cast<size_t>(a)];
}

bool Tracked(const ResultRow& r, int a) {
  return Algo(r, a) && Algo(r, a)->tracking_fraction >= 0.5;
}

// A figure of an algorithm, NaN where the case did not run it.
template <class Member>
double Figure(const ResultRow& r, int a, Member m) {
  return Algo(r, a) ? (*Algo(r, a)).*m : NAN;
}

std::string Html(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else if (c == '"')
      o += "&quot;";
    else if (c == '\'')
      o += "&#39;";
    else
      o += c;
  }
  return o;
}

std::string ReadAll(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

Stat MeanCi(const std::vector<double>& v) {
  Stat s;
  s.n = static_cast<int>(v.size());
  if (v.empty()) return s;
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / s.n;
  if (s.n > 1) {
    double ss = 0;
    for (double x : v) ss += (x - s.mean) * (x - s.mean);
    s.ci = 1.96 * std::sqrt(ss / (s.n - 1)) / std::sqrt(static_cast<double>(s.n));
  }
  return s;
}

double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * (static_cast<double>(v.size()) - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

std::string Condition(const ResultsSchema& schema, const ResultRow& row) {
  std::string c = schema.Value(row, "jitter.level").value_or("");
  if (c == "custom") {
    if (auto m = Number(schema.Value(row, "jitter.max_px"))) c = "custom " + Fmt("%g", *m) + " px";
  }
  return c;
}

std::string Method(const ResultsSchema& schema, const ResultRow& row) {
  return schema.Value(row, kMethodKey).value_or("");
}

namespace {

// The rule of thumb with ΔDSNR_0 the mean over `low` (rows), over the rows `other`.
template <class Low, class Other>
RuleOfThumbTable RuleOver(const ReportRows& r, int a, Low is_low, Other is_other) {
  RuleOfThumbTable t;
  std::vector<double> low;
  for (const auto& row : r.rows) {
    if (is_low(row)) low.push_back(Figure(row, a, &AlgorithmFigures::mean_delta_dsnr_db));
  }
  t.low_runs = static_cast<int>(low.size());
  if (low.empty()) return t;
  t.delta_dsnr_0_db = MeanCi(low).mean;
  for (const auto& row : r.rows) {
    if (!is_other(row)) continue;
    const bool predicted = eval::RuleOfThumbPredictsSuccess(
        Figure(row, a, &AlgorithmFigures::mean_delta_dsnr_db), t.delta_dsnr_0_db);
    const bool actual = Tracked(row, a);
    ++(predicted ? (actual ? t.tp : t.fp) : (actual ? t.fn : t.tn));
  }
  return t;
}

// The rows without a compensation method (the jitter tables' rows).
ReportRows Uncompensated(const ReportRows& r) {
  ReportRows u{r.schema, {}};
  for (const auto& row : r.rows) {
    if (Method(r.schema, row).empty()) u.rows.push_back(row);
  }
  return u;
}

}  // namespace

RuleOfThumbTable RuleOfThumb(const ReportRows& r, int a) {
  auto condition = [&](const ResultRow& row) {
    return Method(r.schema, row).empty() ? Condition(r.schema, row) : std::string();
  };
  return RuleOver(
      r, a, [&](const ResultRow& row) { return condition(row) == "low"; },
      [&](const ResultRow& row) {
        const std::string c = condition(row);
        return !c.empty() && c != "low";
      });
}

namespace {

// The paper figure `figure` of `algorithm` for the cases `rows` of which `in_line` picks
// those of one table line: from a paper row of their part whose select values they all
// hold (jitter lines: some of them) and whose outcome is the line's (or none).
template <class InLine>
std::optional<PaperFigure> FindPaper(const scenarios::SweepSpec* spec, const ReportRows& r,
                                     int algorithm, const std::string& figure,
                                     const std::string& outcome, bool all_rows, InLine in_line) {
  if (!spec) return std::nullopt;
  const std::string column = std::string(kAlgorithms[algorithm]) + "_" + figure;
  for (const auto& part : spec->parts) {
    for (const auto& table : part.paper) {
      for (const auto& pr : table.rows) {
        if (!pr.outcome.empty() && !outcome.empty() && pr.outcome != outcome) continue;
        const auto f = std::find_if(pr.figures.begin(), pr.figures.end(),
                                    [&](const auto& kv) { return kv.first == column; });
        if (f == pr.figures.end()) continue;
        int in = 0, matched = 0;
        for (const auto& row : r.rows) {
          if (row.part != part.name || !in_line(row)) continue;
          ++in;
          bool all = true;
          for (const auto& [key, value] : pr.select)
            all &= scenarios::SameValueText(r.schema.Value(row, key).value_or(""), value);
          matched += all;
        }
        if (matched > 0 && (!all_rows || matched == in))
          return PaperFigure{f->second, table.source, pr.note};
      }
    }
  }
  return std::nullopt;
}

}  // namespace

JitterSection MakeJitterSection(const ReportRows& all, const scenarios::SweepSpec* spec) {
  JitterSection s;
  const ReportRows r = Uncompensated(all);
  std::vector<std::string> conditions;
  for (const auto& row : r.rows) {
    const std::string c = Condition(r.schema, row);
    if (!c.empty() && std::find(conditions.begin(), conditions.end(), c) == conditions.end())
      conditions.push_back(c);
  }
  if (conditions.empty()) return s;
  for (int a = 0; a < static_cast<int>(std::size(kAlgorithms)); ++a) {
    if (!Algo(r.rows[0], a)) continue;
    JitterAlgorithm ja;
    ja.algorithm = a;
    for (const auto& c : conditions) {
      for (const bool ok : {true, false}) {
        std::vector<double> t, f, d;
        for (const auto& row : r.rows) {
          if (Condition(r.schema, row) != c || Tracked(row, a) != ok) continue;
          t.push_back(Figure(row, a, &AlgorithmFigures::mean_tdsnr_db));
          f.push_back(Figure(row, a, &AlgorithmFigures::mean_fdsnr_db));
          d.push_back(Figure(row, a, &AlgorithmFigures::mean_delta_dsnr_db));
        }
        // A paper row describes the runs of its condition; its outcome picks the line. A
        // paper outcome that none of our runs had keeps its line, with n = 0.
        auto in_condition = [&](const ResultRow& row) { return Condition(r.schema, row) == c; };
        JitterLine line{c, ok, MeanCi(t), MeanCi(f), MeanCi(d), {}, {}, {}};
        const std::string outcome = ok ? "success" : "failure";
        line.paper_tdsnr = FindPaper(spec, r, a, "mean_tdsnr_db", outcome, false, in_condition);
        line.paper_fdsnr = FindPaper(spec, r, a, "mean_fdsnr_db", outcome, false, in_condition);
        line.paper_delta_dsnr =
            FindPaper(spec, r, a, "mean_delta_dsnr_db", outcome, false, in_condition);
        if (t.empty() && !line.paper_tdsnr && !line.paper_fdsnr && !line.paper_delta_dsnr) continue;
        ja.lines.push_back(std::move(line));
      }
    }
    ja.rule = RuleOfThumb(r, a);
    s.algorithms.push_back(std::move(ja));
  }
  return s;
}

std::string JitterText(const JitterSection& js) {
  std::string s;
  if (js.algorithms.empty()) return s;
  s += "Jitter study (the paper's Tables I/II): mean over runs, +- 95% confidence interval; "
       "outcome: tracked in >= 50% of in-view frames\n";
  for (const JitterAlgorithm& ja : js.algorithms) {
    s += std::string("  ") + kAlgorithms[ja.algorithm] + "\n";
    char buf[300];
    std::snprintf(buf, sizeof(buf), "    %-16s %-8s %4s %18s %18s %18s\n", "jitter", "outcome", "n",
                  "TDSNR [dB]", "FDSNR [dB]", "dDSNR [dB]");
    s += buf;
    for (const JitterLine& l : ja.lines) {
      if (l.tdsnr.n == 0) continue;  // a paper figure only (the HTML page shows it)
      std::snprintf(buf, sizeof(buf),
                    "    %-16s %-8s %4d %10.2f +- %-5.2f %10.2f +- %-5.2f %10.2f +- %-5.2f\n",
                    l.condition.c_str(), l.success ? "success" : "failure", l.tdsnr.n, l.tdsnr.mean,
                    l.tdsnr.ci, l.fdsnr.mean, l.fdsnr.ci, l.delta_dsnr.mean, l.delta_dsnr.ci);
      s += buf;
    }
    const RuleOfThumbTable& rule = ja.rule;
    if (rule.low_runs == 0) {
      s += "    rule of thumb: no low-jitter runs for dDSNR_0\n";
      continue;
    }
    const int total = rule.tp + rule.fp + rule.fn + rule.tn;
    std::snprintf(buf, sizeof(buf),
                  "    rule of thumb dDSNR_x > 0.5 dDSNR_0 (dDSNR_0 = %.2f dB, %d low-jitter "
                  "runs), %d other runs:\n"
                  "                          tracked   not tracked\n"
                  "      predicted success   %7d   %11d\n"
                  "      predicted failure   %7d   %11d\n"
                  "      accuracy %s\n",
                  rule.delta_dsnr_0_db, rule.low_runs, total, rule.tp, rule.fp, rule.fn, rule.tn,
                  total ? Fmt("%.1f%%", 100.0 * (rule.tp + rule.tn) / total).c_str() : "-");
    s += buf;
  }
  return s;
}

std::string JitterTables(const ReportRows& r) { return JitterText(MakeJitterSection(r, nullptr)); }

StabilizationSection MakeStabilizationSection(const ReportRows& r) {
  StabilizationSection s;
  bool any_condition = false;
  for (const auto& row : r.rows) {
    any_condition |= !Method(r.schema, row).empty() && !Condition(r.schema, row).empty();
  }
  s.by_part = !any_condition;
  auto condition = [&](const ResultRow& row) {
    return s.by_part ? row.part : Condition(r.schema, row);
  };
  std::vector<std::pair<std::string, std::string>> keys;  // method, condition; in file order
  std::vector<std::string> methods;
  for (const auto& row : r.rows) {
    const std::string m = Method(r.schema, row);
    if (m.empty()) continue;
    const std::pair<std::string, std::string> k{m, condition(row)};
    if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
    if (std::find(methods.begin(), methods.end(), m) == methods.end()) methods.push_back(m);
  }
  // Lines by method, then condition (the order the sweep file lists them in).
  std::stable_sort(keys.begin(), keys.end(), [&](const auto& x, const auto& y) {
    return std::find(methods.begin(), methods.end(), x.first) <
           std::find(methods.begin(), methods.end(), y.first);
  });
  for (const auto& [m, c] : keys) {
    StabilizationLine l;
    l.method = m;
    l.condition = c;
    std::vector<double> residual, error, missing, tracking[2], delta[2];
    for (const auto& row : r.rows) {
      if (Method(r.schema, row) != m || condition(row) != c) continue;
      ++l.n;
      const StabilizationFigures& f = row.stabilization;
      if (f.residual_rms_px) residual.push_back(*f.residual_rms_px);
      if (f.error_rms_px) error.push_back(*f.error_rms_px);
      if (f.no_estimate_fraction) missing.push_back(*f.no_estimate_fraction);
      for (int a = 0; a < 2; ++a) {
        if (!Algo(row, a)) continue;
        tracking[a].push_back(Algo(row, a)->tracking_fraction);
        delta[a].push_back(Algo(row, a)->mean_delta_dsnr_db);
        l.tracked[a] += Tracked(row, a);
      }
    }
    l.residual_rms_px = MeanCi(residual);
    l.error_rms_px = MeanCi(error);
    l.no_estimate_fraction = MeanCi(missing);
    for (int a = 0; a < 2; ++a) {
      l.tracking[a] = MeanCi(tracking[a]);
      l.delta_dsnr[a] = MeanCi(delta[a]);
    }
    s.lines.push_back(std::move(l));
  }
  if (s.by_part) return s;
  for (const auto& m : methods) {
    for (int a = 0; a < static_cast<int>(std::size(kAlgorithms)); ++a) {
      auto of_method = [&](const ResultRow& row) {
        return Method(r.schema, row) == m && Algo(row, a);
      };
      auto is_other = [&](const ResultRow& row) {
        return of_method(row) && Condition(r.schema, row) != "low";
      };
      StabilizationRule rule;
      rule.method = m;
      rule.algorithm = a;
      rule.own = RuleOver(
          r, a,
          [&](const ResultRow& row) { return of_method(row) && Condition(r.schema, row) == "low"; },
          is_other);
      rule.uncompensated = RuleOver(
          r, a,
          [&](const ResultRow& row) {
            const std::string rm = Method(r.schema, row);
            return (rm.empty() || rm == "none") && Algo(row, a) &&
                   Condition(r.schema, row) == "low";
          },
          is_other);
      if (rule.own.low_runs == 0 && rule.uncompensated.low_runs == 0) continue;
      if (rule.own.tp + rule.own.fp + rule.own.fn + rule.own.tn == 0 &&
          rule.uncompensated.tp + rule.uncompensated.fp + rule.uncompensated.fn +
                  rule.uncompensated.tn ==
              0)
        continue;  // the method ran no algorithm-a runs under other conditions
      s.rules.push_back(rule);
    }
  }
  return s;
}

namespace {

std::string Accuracy(const RuleOfThumbTable& t) {
  const int total = t.tp + t.fp + t.fn + t.tn;
  if (t.low_runs == 0 || total == 0) return "-";
  return Fmt("%.1f%%", 100.0 * (t.tp + t.tn) / total);
}

}  // namespace

std::string StabilizationText(const StabilizationSection& ss) {
  std::string s;
  if (ss.lines.empty()) return s;
  s += std::string("Stabilisation (stabilization.method) per method and ") +
       (ss.by_part ? "part" : "jitter condition") +
       ": mean over runs, +- 95% confidence interval; residual: the motion left after "
       "compensation, error: of the stage's estimate, both RMS px/frame; no est.: fraction "
       "of frames without an estimate; tracked: runs tracked in >= 50% of in-view frames\n";
  char buf[400];
  std::snprintf(buf, sizeof(buf), "  %-8s %-16s %3s %15s %15s %8s", "method",
                ss.by_part ? "part" : "jitter", "n", "residual [px]", "error [px]", "no est.");
  s += buf;
  for (const char* a : kAlgorithms) {
    std::snprintf(buf, sizeof(buf), " | %-7s %7s %8s %18s", a, "tracked", "fraction", "dDSNR [dB]");
    s += buf;
  }
  s += "\n";
  auto stat = [](const Stat& st, const char* f) {
    return st.n ? Fmt(f, st.mean, st.ci) : std::string("-");
  };
  for (const StabilizationLine& l : ss.lines) {
    std::snprintf(buf, sizeof(buf), "  %-8s %-16s %3d %15s %15s %8s", l.method.c_str(),
                  l.condition.c_str(), l.n, stat(l.residual_rms_px, "%.2f +- %.2f").c_str(),
                  stat(l.error_rms_px, "%.2f +- %.2f").c_str(),
                  stat(l.no_estimate_fraction, "%.2f").c_str());
    s += buf;
    for (int a = 0; a < 2; ++a) {
      const std::string tracked =
          l.tracking[a].n ? std::to_string(l.tracked[a]) + "/" + std::to_string(l.tracking[a].n)
                          : "-";
      std::snprintf(buf, sizeof(buf), " | %-7s %7s %8s %18s", "", tracked.c_str(),
                    stat(l.tracking[a], "%.2f").c_str(),
                    stat(l.delta_dsnr[a], "%.2f +- %.2f").c_str());
      s += buf;
    }
    s += "\n";
  }
  if (ss.rules.empty()) return s;
  s += "  rule of thumb after compensation, dDSNR_x > 0.5 dDSNR_0, over each method's runs of "
       "the other jitter conditions; dDSNR_0 = the mean over (own) the method's low-jitter "
       "runs, (uncomp.) the uncompensated low-jitter runs (no stabilization.method, or none)\n";
  std::snprintf(buf, sizeof(buf), "    %-8s %-8s %4s | %-34s | %-34s\n", "method", "algo", "runs",
                "own: dDSNR_0 (low runs) TP FP FN TN acc",
                "uncomp.: dDSNR_0 (low runs) TP FP FN TN acc");
  s += buf;
  for (const StabilizationRule& r : ss.rules) {
    auto cells = [](const RuleOfThumbTable& t) {
      if (t.low_runs == 0) return std::string("no low-jitter runs");
      char b[120];
      std::snprintf(b, sizeof(b), "%8.2f dB (%2d) %3d %2d %2d %2d %6s", t.delta_dsnr_0_db,
                    t.low_runs, t.tp, t.fp, t.fn, t.tn, Accuracy(t).c_str());
      return std::string(b);
    };
    const RuleOfThumbTable& any = r.own.low_runs ? r.own : r.uncompensated;
    std::snprintf(buf, sizeof(buf), "    %-8s %-8s %4d | %-34s | %-34s\n", r.method.c_str(),
                  kAlgorithms[r.algorithm], any.tp + any.fp + any.fn + any.tn, cells(r.own).c_str(),
                  cells(r.uncompensated).c_str());
    s += buf;
  }
  return s;
}

namespace {
// A breakdown column's heading: the value, "(unset)" for a part that does not set the key.
std::string AxisValueLabel(const std::string& v) { return v.empty() ? "(unset)" : v; }

// "median n/N" of one breakdown cell ("- 0/N" with no detection).
std::string RangeCell(const RangeByValue& c) {
  return QuantileText(c.ranges, 0.5) + " " + std::to_string(c.ranges.size()) + "/" +
         std::to_string(c.n);
}
}  // namespace

std::string GeometryLabel(const GeometryLine& l) {
  return l.method.empty() ? l.part : l.part + " " + l.method;
}

namespace {
// The further keys a detection table is split by (GeometryAxis), with their values.
std::vector<GeometryAxis> BreakdownAxes(const ReportRows& r, const scenarios::SweepSpec* spec) {
  std::vector<GeometryAxis> axes;
  for (const std::string& key : r.schema.varied()) {
    if (key == kMethodKey || key == kTargetValueKey || key == "jitter.level" ||
        key == "jitter.max_px") {
      continue;
    }
    // An axis is a grid key (the spec says which; random draws and a part's own `set`
    // are not), or without the spec a key with a few values each taken by several rows.
    // Either way it must vary within some part, not only between parts.
    bool in_grid = false;
    if (spec) {
      for (const auto& part : spec->parts) {
        for (const auto& g : part.grid) in_grid |= g.key == key;
      }
      if (!in_grid) continue;
    }
    GeometryAxis axis;
    axis.key = key;
    std::vector<int> count;
    std::vector<std::pair<std::string, std::string>> part_value;
    bool varies_in_a_part = false;
    for (const auto& row : r.rows) {
      const std::string v = r.schema.Value(row, key).value_or("");
      const auto at = std::find(axis.values.begin(), axis.values.end(), v);
      if (at == axis.values.end()) {
        axis.values.push_back(v);
        count.push_back(1);
      } else {
        ++count[static_cast<size_t>(at - axis.values.begin())];
      }
      const auto seen = std::find_if(part_value.begin(), part_value.end(),
                                     [&](const auto& pv) { return pv.first == row.part; });
      if (seen == part_value.end()) {
        part_value.emplace_back(row.part, v);
      } else {
        varies_in_a_part |= seen->second != v;
      }
    }
    constexpr size_t kMaxUnlistedValues = 12;
    const bool few = axis.values.size() <= kMaxUnlistedValues &&
                     std::all_of(count.begin(), count.end(), [](int n) { return n >= 2; });
    if (varies_in_a_part && (in_grid || few)) axes.push_back(std::move(axis));
  }
  return axes;
}
}  // namespace

GeometrySection MakeGeometrySection(const ReportRows& r, const scenarios::SweepSpec* spec) {
  GeometrySection s;
  // Per part, and per method where the sweep varies stabilization.method (the methods
  // pooled would mix compensated and raw detections).
  std::vector<std::pair<std::string, std::string>> keys;
  for (const auto& row : r.rows) {
    const std::pair<std::string, std::string> k{row.part, Method(r.schema, row)};
    if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
  }
  std::vector<std::string> parts;
  for (const auto& k : keys) {
    if (std::find(parts.begin(), parts.end(), k.first) == parts.end()) parts.push_back(k.first);
  }
  std::stable_sort(keys.begin(), keys.end(), [&](const auto& x, const auto& y) {
    return std::find(parts.begin(), parts.end(), x.first) <
           std::find(parts.begin(), parts.end(), y.first);
  });
  s.axes = BreakdownAxes(r, spec);
  for (const auto& [p, method] : keys) {
    for (int a = 0; a < static_cast<int>(std::size(kAlgorithms)); ++a) {
      GeometryLine l;
      l.part = p;
      l.method = method;
      l.algorithm = a;
      auto in_line = [&](const ResultRow& row) {
        return row.part == p && Method(r.schema, row) == method && Algo(row, a);
      };
      std::vector<std::vector<RangeByValue>> cells;  // [axis][value]
      for (const GeometryAxis& axis : s.axes) cells.emplace_back(axis.values.size());
      for (const auto& row : r.rows) {
        if (!in_line(row)) continue;
        const auto& range = Algo(row, a)->detection_range_m;
        ++l.n;
        if (range) l.ranges.push_back(*range);
        if (Algo(row, a)->operational_range_m) {
          l.operational_ranges.push_back(*Algo(row, a)->operational_range_m);
        }
        if (Algo(row, a)->meets_12_5s_rule) ++l.meets_12_5s;
        for (size_t i = 0; i < s.axes.size(); ++i) {
          const std::vector<std::string>& values = s.axes[i].values;
          const std::string v = r.schema.Value(row, s.axes[i].key).value_or("");
          RangeByValue& c = cells[i][static_cast<size_t>(
              std::find(values.begin(), values.end(), v) - values.begin())];
          ++c.n;
          if (range) c.ranges.push_back(*range);
        }
      }
      if (l.n == 0) continue;
      for (size_t i = 0; i < s.axes.size(); ++i) s.axes[i].cells.push_back(std::move(cells[i]));
      for (double R : {250.0, 500.0, 750.0, 1000.0, 1500.0, 2000.0, 3000.0}) {
        const auto k =
            std::count_if(l.ranges.begin(), l.ranges.end(), [R](double x) { return x >= R; });
        l.probability.emplace_back(R, static_cast<double>(k) / l.n);
      }
      l.paper_range = FindPaper(spec, r, a, "detection_range_m", "", true, in_line);
      s.lines.push_back(std::move(l));
    }
  }
  return s;
}

std::string GeometryText(const GeometrySection& gs) {
  bool by_method = false;
  for (const GeometryLine& l : gs.lines) by_method |= !l.method.empty();
  std::string s = std::string("Detection (consistent detection in the paper's sense) per part") +
                  (by_method ? ", stabilization.method" : "") + " and algorithm\n";
  char buf[300];
  std::snprintf(buf, sizeof(buf), "  %-*s %-8s %4s %9s %8s %8s %8s %8s %8s %12s\n",
                by_method ? 20 : 14, by_method ? "part method" : "part", "algo", "n", "detected",
                "min [m]", "p25", "median", "p75", "max", ">=12.5 s TTI");
  s += buf;
  std::string prob = "Probability of detection at range R or farther\n";
  std::string op =
      "Operational detection (the threshold in use is exceeded on 10 successive frames, each "
      "declared on the target)\n";
  const int w = by_method ? 20 : 14;  // "engagement1 hybrid"
  std::snprintf(buf, sizeof(buf), "  %-*s %-8s %4s %9s %8s %8s %8s\n", w,
                by_method ? "part method" : "part", "algo", "n", "detected", "min [m]", "median",
                "max");
  op += buf;
  for (const GeometryLine& l : gs.lines) {
    const std::string label = GeometryLabel(l);
    const char* name = kAlgorithms[l.algorithm];
    const auto& range = l.ranges;
    if (range.empty()) {
      std::snprintf(buf, sizeof(buf), "  %-*s %-8s %4d %8.0f%% %8s %8s %8s %8s %8s %11.0f%%\n", w,
                    label.c_str(), name, l.n, 0.0, "-", "-", "-", "-", "-", 0.0);
    } else {
      std::snprintf(buf, sizeof(buf),
                    "  %-*s %-8s %4d %8.0f%% %8.0f %8.0f %8.0f %8.0f %8.0f %11.0f%%\n", w,
                    label.c_str(), name, l.n, 100.0 * static_cast<double>(range.size()) / l.n,
                    Quantile(range, 0), Quantile(range, 0.25), Quantile(range, 0.5),
                    Quantile(range, 0.75), Quantile(range, 1), 100.0 * l.meets_12_5s / l.n);
    }
    s += buf;
    const auto& o = l.operational_ranges;
    auto q = [&](double p) { return QuantileText(o, p); };
    std::snprintf(buf, sizeof(buf), "  %-*s %-8s %4d %8.0f%% %8s %8s %8s\n", w, label.c_str(), name,
                  l.n, 100.0 * static_cast<double>(o.size()) / l.n, q(0).c_str(), q(0.5).c_str(),
                  q(1).c_str());
    op += buf;
    prob += "  " + label + " " + name + ":";
    for (const auto& [R, p] : l.probability) {
      prob += Fmt(" %.0f m %.2f", R, p);
      prob += ",";
    }
    prob.pop_back();
    prob += "\n";
  }
  std::string by_axis;
  for (const GeometryAxis& axis : gs.axes) {
    by_axis +=
        "Detection range by " + axis.key + " (median of the detected runs [m], detected/runs)\n";
    std::snprintf(buf, sizeof(buf), "  %-*s %-8s", w, by_method ? "part method" : "part", "algo");
    by_axis += buf;
    // Each column as wide as its value (values are never cut: two that differ late must
    // not look alike) and its cells.
    std::vector<int> width(axis.values.size(), 12);
    for (size_t j = 0; j < axis.values.size(); ++j) {
      width[j] = std::max(width[j], static_cast<int>(AxisValueLabel(axis.values[j]).size()));
      for (const auto& cells : axis.cells) {
        width[j] = std::max(width[j], static_cast<int>(RangeCell(cells[j]).size()));
      }
    }
    const auto right_aligned = [&](const std::string& text, int columns) {
      by_axis.append(1 + static_cast<size_t>(columns) - text.size(), ' ');
      by_axis += text;
    };
    for (size_t j = 0; j < axis.values.size(); ++j) {
      right_aligned(AxisValueLabel(axis.values[j]), width[j]);
    }
    by_axis += "\n";
    for (size_t i = 0; i < gs.lines.size(); ++i) {
      const GeometryLine& l = gs.lines[i];
      std::snprintf(buf, sizeof(buf), "  %-*s %-8s", w, GeometryLabel(l).c_str(),
                    kAlgorithms[l.algorithm]);
      by_axis += buf;
      for (size_t j = 0; j < axis.cells[i].size(); ++j) {
        right_aligned(RangeCell(axis.cells[i][j]), width[j]);
      }
      by_axis += "\n";
    }
  }
  return s + prob + op + by_axis;
}

std::string GeometryTables(const ReportRows& r) {
  return GeometryText(MakeGeometrySection(r, nullptr));
}

// A sweep may vary eval.target_value (P_T as the target pixels' peak or mean). ΔDSNR of
// the two definitions must not be pooled, and each case is there once per value, so the
// tables are made per value.
std::vector<std::pair<std::string, ReportRows>> ByTargetValue(const ReportRows& r) {
  const int column = r.schema.VariedIndex(kTargetValueKey);
  if (column < 0) return {{"", r}};
  std::vector<std::pair<std::string, ReportRows>> groups;
  for (const ResultRow& row : r.rows) {
    const std::string& v = row.values[static_cast<size_t>(column)];
    auto g = std::find_if(groups.begin(), groups.end(),
                          [&](const auto& group) { return group.first == v; });
    if (g == groups.end()) g = groups.insert(groups.end(), {v, ReportRows{r.schema, {}}});
    g->second.rows.push_back(row);
  }
  if (groups.size() < 2) return {{"", r}};
  return groups;
}

namespace {

struct ScenarioConfigSummary {
  std::string target_value, jitter, jitter_model;
  int max_frames = 0;
};
// The settings of case `index` that the definition shows (its scenario as the case ran).
ScenarioConfigSummary SummariseCase(const scenarios::SweepSpec& spec, int index) {
  ScenarioConfigSummary c;
  const scenarios::ScenarioConfig config = CaseScenario(spec, ExpandCase(spec, index));
  c.target_value = eval::TargetValueName(config.eval.target_value);
  c.max_frames = config.max_frames;
  const YAML::Node tree = YAML::Load(scenarios::EmitScenario(config));
  const YAML::Node j = tree["jitter"];
  c.jitter = scenarios::NodeText(j);
  const std::string level = j["level"] ? j["level"].Scalar() : "";
  const sim::JitterBand band = config.sim.jitter.Band();
  c.jitter_model = level == "none" ? std::string("none: no jitter")
                                   : level + ": " + Fmt("%g-%g px/frame", band.min_px, band.max_px);
  if (level != "none") {
    c.jitter_model += config.sim.jitter.model == sim::JitterModel::kIndependent
                          ? "; independent: each frame a displacement of uniform magnitude in "
                            "the band and a uniform random direction"
                          : "; band-limited: an airframe vibration plus a gust term, every "
                            "frame's displacement in the band";
  }
  return c;
}

}  // namespace

StudyDefinition LoadStudyDefinition(const SweepResults& results) {
  StudyDefinition d;
  const fs::path copy = fs::path(results.dir) / "sweep.yaml";
  const std::string original = results.manifest.value("sweep_file", std::string());
  try {
    if (results.dir.empty() || !fs::exists(copy))
      throw Error("no copy of the sweep file", "", copy);
    // Base paths are relative to the original file's folder.
    const std::string source_dir =
        original.empty() ? results.dir : fs::path(original).parent_path().string();
    d.spec = scenarios::LoadSweepString(ReadAll(copy.string()), copy.string(), source_dir);
    d.changed = d.spec->Hash() != results.manifest.value("sweep_hash", std::string());
    for (const auto& part : d.spec->parts) {
      StudyPart sp;
      sp.name = part.name;
      sp.base = fs::path(part.base_name).lexically_normal().string();
      sp.first_case = part.first_case;
      sp.cases = part.NumCases();
      sp.repetitions = part.repetitions;
      for (const auto& [k, v] : part.set)
        sp.varied.push_back("set " + k + ": " + scenarios::NodeText(v));
      for (const auto& g : part.grid) {
        std::string vs;
        for (const auto& v : g.values) vs += (vs.empty() ? "" : ", ") + scenarios::NodeText(v);
        sp.varied.push_back("grid " + g.key + ": [" + vs + "]");
      }
      for (const auto& q : part.random) {
        using K = scenarios::SweepParameter::Kind;
        std::string dist;
        if (q.kind == K::kUniform) dist = "uniform [" + Fmt("%g, %g", q.a, q.b) + ")";
        if (q.kind == K::kLogUniform) dist = "log-uniform [" + Fmt("%g, %g", q.a, q.b) + ")";
        if (q.kind == K::kNormal) dist = "normal mean " + Fmt("%g sigma %g", q.a, q.b);
        if (q.kind == K::kChoice || q.kind == K::kList) {
          for (const auto& v : q.values)
            dist += (dist.empty() ? "choice of " : ", ") + scenarios::NodeText(v);
        }
        sp.varied.push_back("random " + q.key + ": " + dist + (q.integer ? ", rounded" : ""));
      }
      for (const auto& [k, src] : part.link) sp.varied.push_back("link " + k + " = " + src);
      try {
        const ScenarioConfigSummary c = SummariseCase(*d.spec, part.first_case);
        sp.target_value = c.target_value;
        sp.jitter = c.jitter;
        sp.jitter_model = c.jitter_model;
        sp.max_frames = c.max_frames;
      } catch (const std::exception& e) {
        // A case that does not load was recorded failed; the part's definition stays.
        sp.target_value = sp.jitter = sp.jitter_model =
            std::string("(its first case does not load: ") + e.what() + ")";
        sp.max_frames = -1;
      }
      d.parts.push_back(std::move(sp));
    }
  } catch (const std::exception& e) {
    d.spec.reset();
    d.parts.clear();
    d.error = e.what();
  }
  return d;
}

// ---- The closed loop -------------------------------------------------------------------

namespace {

// A results row's paired outcome as the risk-ratio statistics take it: the events and the
// trigger alert's lead before each (the row holds no more).
daa::PairedOutcome PairedOf(const DaaFigures& f) {
  const std::string astm = daa::AstmF3442WellClear().name;
  const std::string do365 = daa::Do365NonCooperativeWellClear().name;
  auto outcome = [&](bool nmac, bool lowc_astm, bool lowc_do365, bool unequipped) {
    daa::EncounterOutcome o;
    o.alert_levels = {"trigger"};
    auto event = [&](const std::string& name, bool occurred, const std::optional<double>& lead) {
      daa::EventOutcome e;
      e.name = name;
      if (occurred) e.t_entry_s = 0;
      e.alert_lead_s = {occurred && unequipped ? lead : std::nullopt};
      if (!f.alert_time_s) e.alert_lead_s = {};
      return e;
    };
    o.nmac = event("nmac", nmac, f.alert_lead_nmac_s);
    o.loss_of_well_clear = {event(astm, lowc_astm, f.alert_lead_lowc_astm_s),
                            event(do365, lowc_do365, f.alert_lead_lowc_do365_s)};
    if (!f.alert_time_s) o.alert_levels.clear();
    return o;
  };
  daa::PairedOutcome p;
  p.weight = f.weight;
  p.equipped = outcome(f.nmac_equipped, f.lowc_astm_equipped, f.lowc_do365_equipped, false);
  p.unequipped = outcome(f.nmac_unequipped, f.lowc_astm_unequipped, f.lowc_do365_unequipped, true);
  return p;
}

std::optional<double> Median(std::vector<double> v) {
  if (v.empty()) return std::nullopt;
  return Quantile(std::move(v), 0.5);
}

std::string RatioText(const daa::RatioEstimate& r) {
  char b[96];
  if (!r.value) {
    std::snprintf(b, sizeof(b), "undefined (no unequipped event)");
  } else if (r.ci) {
    std::snprintf(b, sizeof(b), "%.3f [%.3f, %.3f]", *r.value, r.ci->low, r.ci->high);
  } else {
    std::snprintf(b, sizeof(b), "%.3f [CI undefined]", *r.value);
  }
  return b;
}

// The parts of the rows that `has` accepts, in first-seen order.
template <class Has>
std::vector<std::string> PartsOf(const ReportRows& r, Has has) {
  std::vector<std::string> parts;
  for (const ResultRow& row : r.rows) {
    if (has(row) && std::find(parts.begin(), parts.end(), row.part) == parts.end())
      parts.push_back(row.part);
  }
  return parts;
}

}  // namespace

DaaSection MakeDaaSection(const ReportRows& r, uint64_t bootstrap_seed, double frame_rate_hz) {
  DaaSection s;
  for (const std::string& part :
       PartsOf(r, [](const ResultRow& row) { return row.daa.has_value(); })) {
    DaaLine l;
    l.part = part;
    std::vector<daa::PairedOutcome> pairs;
    std::vector<double> first, confirm, to_confirm, bearing, rate;
    double false_tracks = 0, frames = 0;
    for (const ResultRow& row : r.rows) {
      if (row.part != part || !row.daa) continue;
      const DaaFigures& f = *row.daa;
      pairs.push_back(PairedOf(f));
      ++l.n;
      l.alerted += f.alert_time_s.has_value();
      l.manoeuvred += f.manoeuvre_start_s.has_value();
      false_tracks += f.false_tracks;
      frames += row.frames;
      if (f.time_to_confirm_s) to_confirm.push_back(*f.time_to_confirm_s);
      if (f.bearing_rms_mrad) bearing.push_back(*f.bearing_rms_mrad);
      if (f.bearing_rate_rms_mradps) rate.push_back(*f.bearing_rate_rms_mradps);
      if (f.first_declaration_range_m) first.push_back(*f.first_declaration_range_m);
      if (f.confirm_range_m) confirm.push_back(*f.confirm_range_m);
    }
    l.mean_false_tracks = false_tracks / l.n;
    l.median_first_declaration_range_m = Median(first);
    l.median_confirm_range_m = Median(confirm);
    l.median_time_to_confirm_s = Median(to_confirm);
    l.median_bearing_rms_mrad = Median(bearing);
    l.median_bearing_rate_rms_mradps = Median(rate);
    if (frames > 0) l.false_tracks_per_hour = false_tracks / (frames / frame_rate_hz / 3600);
    daa::BootstrapConfig b;
    b.seed = bootstrap_seed;
    l.summary = daa::SummarizeRiskRatio(pairs, b);
    l.leads = daa::SummarizeLeadTimes(pairs);
    s.lines.push_back(std::move(l));
  }
  return s;
}

std::string DaaText(const DaaSection& s) {
  if (s.lines.empty()) return "";
  std::string t =
      "Closed loop (docs/daa.md): each encounter flown equipped and unequipped; ratios are "
      "weighted (importance sampling), 95 % CIs from a paired bootstrap\n";
  char b[512];
  for (const DaaLine& l : s.lines) {
    const daa::RiskRatioSummary& m = l.summary;
    std::snprintf(b, sizeof(b),
                  "  %s: %d encounters (sum of weights %.2f, effective sample size %.1f); "
                  "alerted %d, manoeuvred %d; false tracks %.2f per encounter\n",
                  l.part.c_str(), l.n, m.total_weight, m.effective_sample_size, l.alerted,
                  l.manoeuvred, l.mean_false_tracks);
    t += b;
    std::snprintf(b, sizeof(b),
                  "    NMAC: %d unequipped, %d equipped (%d induced); risk ratio %s\n",
                  m.nmac.denominator_count, m.nmac.numerator_count, m.induced_nmac_count,
                  RatioText(m.nmac).c_str());
    t += b;
    for (size_t i = 0; i < m.volume_names.size(); ++i) {
      const daa::RatioEstimate& v = m.loss_of_well_clear[i];
      std::snprintf(
          b, sizeof(b), "    loss of well clear (%s): %d unequipped, %d equipped; ratio %s\n",
          m.volume_names[i].c_str(), v.denominator_count, v.numerator_count, RatioText(v).c_str());
      t += b;
    }
    auto range = [](const std::optional<double>& v) {
      char x[32] = "-";
      if (v) std::snprintf(x, sizeof(x), "%.0f m", *v);
      return std::string(x);
    };
    std::snprintf(
        b, sizeof(b), "    median range at first declaration %s, at the confirmed track %s\n",
        range(l.median_first_declaration_range_m).c_str(), range(l.median_confirm_range_m).c_str());
    t += b;
    auto fig = [](const std::optional<double>& v, const char* unit) {
      char x[32] = "-";
      if (v) std::snprintf(x, sizeof(x), "%.2f %s", *v, unit);
      return std::string(x);
    };
    std::snprintf(b, sizeof(b),
                  "    tracker (medians): first declaration to confirmed track %s, bearing RMS %s, "
                  "rate RMS %s (SC-228 parametric: 1 mrad, 1.4 mrad/s); %.0f false tracks per "
                  "hour\n",
                  fig(l.median_time_to_confirm_s, "s").c_str(),
                  fig(l.median_bearing_rms_mrad, "mrad").c_str(),
                  fig(l.median_bearing_rate_rms_mradps, "mrad/s").c_str(), l.false_tracks_per_hour);
    t += b;
    for (const daa::LeadTimeSummary& d : l.leads) {
      if (d.count + d.missed == 0) continue;
      std::string q;
      for (size_t i = 0; i < d.lead_s.size(); ++i) {
        char x[48];
        std::snprintf(x, sizeof(x), "%sp%.0f %.1f s", i ? ", " : "", 100 * d.probabilities[i],
                      d.lead_s[i]);
        q += x;
      }
      std::snprintf(b, sizeof(b),
                    "    alert lead before unequipped %s: %d alerted, %d missed%s%s\n",
                    d.event.c_str(), d.count, d.missed, q.empty() ? "" : "; ", q.c_str());
      t += b;
    }
  }
  return t;
}

namespace {
// P(X <= k) for X ~ Poisson(mean), summed in log space (k up to the millions).
double PoissonCdf(int k, double mean) {
  if (mean <= 0) return 1;
  double sum = 0, log_term = -mean;  // log P(X = 0)
  for (int i = 0; i <= k; ++i) {
    if (i > 0) log_term += std::log(mean) - std::log(static_cast<double>(i));
    sum += std::exp(log_term);
  }
  return std::min(sum, 1.0);
}

// The mean at which f(mean) (monotone decreasing in mean) equals target, by bisection.
template <class F>
double SolveDecreasing(F f, double target, double hi) {
  double lo = 0;
  while (f(hi) > target) hi *= 2;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * (1 + hi); ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) > target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

ClutterRate RateOf(int count, double observed_s) {
  ClutterRate r;
  r.count = count;
  if (observed_s <= 0) return r;
  const double per = 3600.0 / observed_s;
  const auto [lo, hi] = PoissonCi95(count);
  r.per_hour = count * per;
  r.low = lo * per;
  r.high = hi * per;
  return r;
}
}  // namespace

std::pair<double, double> PoissonCi95(int k) {
  DAASIM_REQUIRE(k >= 0, "PoissonCi95 count", k, "must be >= 0");
  // Upper: P(X <= k; U) = 0.025. Lower (k > 0): P(X >= k; L) = 0.025, i.e.
  // P(X <= k - 1; L) = 0.975.
  const double hi = SolveDecreasing([k](double m) { return PoissonCdf(k, m); }, 0.025, k + 10.0);
  const double lo =
      k == 0 ? 0 : SolveDecreasing([k](double m) { return PoissonCdf(k - 1, m); }, 0.975, k + 10.0);
  return {lo, hi};
}

ClutterSection MakeClutterSection(const ReportRows& r) {
  ClutterSection s;
  for (const std::string& part :
       PartsOf(r, [](const ResultRow& row) { return row.observed_s.has_value(); })) {
    // Within a part, one line per combination of the keys its rows vary (birds.count
    // off and on), so that what each changes is not pooled away.
    std::vector<const ResultRow*> rows;
    for (const ResultRow& row : r.rows) {
      if (row.part == part && row.observed_s) rows.push_back(&row);
    }
    std::vector<size_t> keys;
    for (size_t k = 0; k < r.schema.varied().size(); ++k) {
      for (const ResultRow* row : rows) {
        if (row->values[k] != rows.front()->values[k]) {
          keys.push_back(k);
          break;
        }
      }
    }
    std::vector<std::string> conditions;
    auto condition = [&](const ResultRow& row) {
      std::string c;
      for (size_t k : keys)
        c += (c.empty() ? "" : " ") + r.schema.varied()[k] + "=" + row.values[k];
      return c;
    };
    for (const ResultRow* row : rows) {
      if (std::find(conditions.begin(), conditions.end(), condition(*row)) == conditions.end())
        conditions.push_back(condition(*row));
    }
    for (const std::string& cond : conditions) {
      for (int a = 0; a < static_cast<int>(std::size(kAlgorithms)); ++a) {
        ClutterLine l;
        l.part = part;
        l.condition = cond;
        l.algorithm = a;
        int above = 0, below = 0, birds = 0, total = 0;
        for (const ResultRow* row : rows) {
          const std::optional<ClutterFigures>& c = row->clutter[static_cast<size_t>(a)];
          if (!c || condition(*row) != cond) continue;
          ++l.n;
          l.observed_s += *row->observed_s;
          above += c->fa_above_horizon;
          below += c->fa_below_horizon;
          birds += c->fa_birds;
          total += Algo(*row, a) ? Algo(*row, a)->false_alarms : 0;
          if (std::find(l.thresholds.begin(), l.thresholds.end(), c->threshold) ==
              l.thresholds.end())
            l.thresholds.push_back(c->threshold);
        }
        if (l.n == 0) continue;
        std::sort(l.thresholds.begin(), l.thresholds.end());
        l.above = RateOf(above, l.observed_s);
        l.below = RateOf(below, l.observed_s);
        l.birds = RateOf(birds, l.observed_s);
        l.total = RateOf(total, l.observed_s);
        s.lines.push_back(std::move(l));
      }
    }
  }
  return s;
}

namespace {
std::string ThresholdsText(const std::vector<double>& v) {
  std::string t;
  for (double x : v) t += (t.empty() ? "" : ", ") + Fmt("%g", x);
  return t;
}
std::string ClutterLabel(const ClutterLine& l) {
  return l.condition.empty() ? l.part : l.part + " " + l.condition;
}
std::string RateText(const ClutterRate& r) {
  char b[96];
  std::snprintf(b, sizeof(b), "%.0f [%.0f, %.0f] (%d)", r.per_hour, r.low, r.high, r.count);
  return b;
}
}  // namespace

std::string ClutterText(const ClutterSection& s) {
  if (s.lines.empty()) return "";
  std::string t =
      "What clutter costs (docs/metrics.md): false alarms per hour at the operational "
      "thresholds (eta for the HMM, lambda for Viterbi), off birds above and below the visible "
      "horizon, on birds, and all; rate [95 % Poisson interval] (count)\n";
  char b[640];
  std::snprintf(b, sizeof(b), "  %-34s %-8s %-9s %4s %9s  %-24s %-24s %-24s %-24s\n", "part",
                "algo", "threshold", "runs", "observed", "above horizon /h", "below horizon /h",
                "on birds /h", "all /h");
  t += b;
  for (const ClutterLine& l : s.lines) {
    std::snprintf(b, sizeof(b), "  %-34s %-8s %-9s %4d %8.1fs  %-24s %-24s %-24s %-24s\n",
                  ClutterLabel(l).c_str(), kAlgorithms[l.algorithm],
                  ThresholdsText(l.thresholds).c_str(), l.n, l.observed_s,
                  RateText(l.above).c_str(), RateText(l.below).c_str(), RateText(l.birds).c_str(),
                  RateText(l.total).c_str());
    t += b;
  }
  return t;
}

Report MakeReport(const SweepResults& results) {
  if (!results.schema)
    throw Error("no results yet (results.csv is missing or empty)", "", results.dir);
  Report rep;
  rep.name = results.manifest.value("name", std::string("?"));
  rep.dir = results.dir;
  rep.sweep_file = results.manifest.value("sweep_file", std::string());
  rep.cases = results.cases();
  rep.ok.schema = *results.schema;
  int failed = 0;
  for (const auto& [i, row] : results.rows) {
    rep.all.push_back(row);
    if (row.ok()) {
      rep.ok.rows.push_back(row);
    } else {
      ++failed;
    }
  }
  // A part that does not set eval.target_value leaves its cell empty: it ran with the
  // default, and is reported (and plotted) under that value.
  const int tv = rep.ok.schema.VariedIndex(kTargetValueKey);
  if (tv >= 0) {
    for (ResultRow& row : rep.ok.rows) {
      std::string& v = row.values[static_cast<size_t>(tv)];
      if (v.empty()) v = eval::TargetValueName(eval::EvalConfig{}.target_value);
    }
  }
  rep.study = LoadStudyDefinition(results);
  if (rep.study.spec) rep.description = rep.study.spec->description;
  const scenarios::SweepSpec* spec = rep.study.spec ? &*rep.study.spec : nullptr;
  rep.text = "daasim report " + rep.name + ": " + std::to_string(results.rows.size()) + " of " +
             std::to_string(results.cases()) + " cases (" + std::to_string(rep.ok.rows.size()) +
             " ok, " + std::to_string(failed) + " failed)\n\n";
  // Sections: the jitter tables where the rows have jitter levels; the geometry tables
  // where the sweep varies the engagement or the intruder, or has no jitter levels.
  for (const auto& c : rep.ok.schema.varied())
    rep.geometry_section |= c.rfind("engagement.", 0) == 0 || c.rfind("intruder.", 0) == 0;
  for (const auto& [value, rows] : ByTargetValue(rep.ok)) {
    if (!value.empty()) rep.text += "P_T = " + value + " (" + kTargetValueKey + ")\n";
    ReportGroup g;
    g.target_value = value;
    g.jitter = MakeJitterSection(rows, spec);
    const std::string jitter = JitterText(g.jitter);
    if (!jitter.empty()) rep.text += jitter + "\n";
    rep.jitter_section |= !jitter.empty();
    g.stabilization = MakeStabilizationSection(rows);
    const std::string stabilization = StabilizationText(g.stabilization);
    if (!stabilization.empty()) rep.text += stabilization + "\n";
    rep.stabilization_section |= !stabilization.empty();
    if (rep.ok.schema.daa()) {
      g.daa = MakeDaaSection(rows, spec ? spec->seed : 1);
      rep.text += DaaText(*g.daa) + "\n";
      rep.daa_section = true;
    }
    if (rep.ok.schema.clutter()) {
      g.clutter = MakeClutterSection(rows);
      const std::string clutter = ClutterText(*g.clutter);
      if (!clutter.empty()) rep.text += clutter + "\n";
      rep.clutter_section |= !clutter.empty();
    }
    if (rep.geometry_section || (jitter.empty() && !rep.ok.schema.daa())) {
      g.geometry = MakeGeometrySection(rows, spec);
      rep.text += GeometryText(*g.geometry);
    }
    rep.groups.push_back(std::move(g));
  }
  rep.geometry_section |= !rep.jitter_section && !rep.daa_section;
  return rep;
}

std::string DaaRatiosCsv(const Report& report) {
  std::string csv = "part,metric,value,low,high\n";
  auto cell = [](const std::optional<double>& v) {
    return v ? scenarios::FormatDouble(*v) : std::string();
  };
  for (const ReportGroup& g : report.groups) {
    if (!g.daa) continue;
    for (const DaaLine& l : g.daa->lines) {
      auto add = [&](const std::string& metric, const daa::RatioEstimate& r) {
        csv += CsvCell(l.part) + "," + metric + "," + cell(r.value) + "," +
               cell(r.ci ? std::optional<double>(r.ci->low) : std::nullopt) + "," +
               cell(r.ci ? std::optional<double>(r.ci->high) : std::nullopt) + "\n";
      };
      add("nmac", l.summary.nmac);
      for (size_t i = 0; i < l.summary.volume_names.size(); ++i)
        add(l.summary.volume_names[i], l.summary.loss_of_well_clear[i]);
    }
  }
  return csv;
}

std::string RowsCsv(const ReportRows& r) {
  std::string s = r.schema.Header() + "\n";
  for (const auto& row : r.rows) s += r.schema.FormatRow(row) + "\n";
  return s;
}

std::string Base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) |
                       (static_cast<unsigned char>(in[i + 1]) << 8) |
                       static_cast<unsigned char>(in[i + 2]);
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += t[(v >> 6) & 63];
    out += t[v & 63];
  }
  if (i + 1 == in.size()) {
    const unsigned v = static_cast<unsigned char>(in[i]) << 16;
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == in.size()) {
    const unsigned v =
        (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8);
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += t[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

std::string PaperMarksCsv(const Report& rep) {
  std::string s = "target_value,kind,label,algorithm,outcome,figure,value,source\n";
  auto add = [&](const std::string& tv, const char* kind, const std::string& label, int a,
                 const std::string& outcome, const char* figure,
                 const std::optional<PaperFigure>& f) {
    if (!f) return;
    s += CsvCell(tv) + "," + kind + "," + CsvCell(label) + "," + kAlgorithms[a] + "," + outcome +
         "," + figure + "," + Fmt("%.17g", f->value) + "," + CsvCell(f->source) + "\n";
  };
  for (const ReportGroup& g : rep.groups) {
    for (const JitterAlgorithm& ja : g.jitter.algorithms) {
      for (const JitterLine& l : ja.lines)
        add(g.target_value, "jitter", l.condition, ja.algorithm, l.success ? "success" : "failure",
            "mean_delta_dsnr_db", l.paper_delta_dsnr);
    }
    if (!g.geometry) continue;
    for (const GeometryLine& l : g.geometry->lines)
      add(g.target_value, "geometry", GeometryLabel(l), l.algorithm, "", "detection_range_m",
          l.paper_range);
  }
  return s;
}

namespace {

const char* AlgorithmTitle(int a) { return a == 0 ? "HMM filter bank" : "Viterbi-based filter"; }

std::string Td(const std::string& s, const char* cls = nullptr) {
  return std::string("<td") + (cls ? std::string(" class=\"") + cls + "\"" : "") + ">" + Html(s) +
         "</td>";
}

// The paper's sources of one table, numbered for its cells' [n] marks.
class Sources {
 public:
  std::string Cell(const std::optional<PaperFigure>& f, const char* format = "%.2f") {
    if (!f) return "<td class=\"paper\">-</td>";
    auto it = std::find(list_.begin(), list_.end(), f->source);
    if (it == list_.end()) it = list_.insert(list_.end(), f->source);
    const std::string n = std::to_string(it - list_.begin() + 1);
    return "<td class=\"paper\">" + Html(Fmt(format, f->value)) + " <sup>[" + n + "]</sup>" +
           (f->note.empty() ? "" : "<br><span class=\"note\">" + Html(f->note) + "</span>") +
           "</td>";
  }
  std::string Caption(const std::string& text) const {
    std::string c = "<caption>" + Html(text);
    for (size_t i = 0; i < list_.size(); ++i)
      c += "<br><span class=\"src\">[" + std::to_string(i + 1) + "] paper: " + Html(list_[i]) +
           "</span>";
    return c + "</caption>";
  }

 private:
  std::vector<std::string> list_;
};

std::string Th(const std::vector<std::string>& cells) {
  std::string s = "<thead><tr>";
  for (const auto& c : cells) s += "<th>" + Html(c) + "</th>";
  return s + "</tr></thead>";
}

std::string MeanCiText(const Stat& s) { return Fmt("%.2f", s.mean) + " ± " + Fmt("%.2f", s.ci); }

std::string JitterHtml(const JitterSection& js) {
  std::string h;
  bool any_paper = false;
  for (const auto& ja : js.algorithms) {
    for (const auto& l : ja.lines)
      any_paper |= l.paper_tdsnr || l.paper_fdsnr || l.paper_delta_dsnr;
  }
  for (const JitterAlgorithm& ja : js.algorithms) {
    h += "<h4>" + Html(AlgorithmTitle(ja.algorithm)) + " (" + kAlgorithms[ja.algorithm] +
         ")</h4>\n<table class=\"jitter\">";
    Sources src;
    std::string body = "<tbody>";
    for (const JitterLine& l : ja.lines) {
      auto ours = [&](const Stat& st) { return Td(st.n ? MeanCiText(st) : "no runs", "num"); };
      body += "<tr>" + Td(l.condition, "label") + Td(l.success ? "success" : "failure") +
              Td(std::to_string(l.tdsnr.n), "num") + ours(l.tdsnr) +
              (any_paper ? src.Cell(l.paper_tdsnr) : "") + ours(l.fdsnr) +
              (any_paper ? src.Cell(l.paper_fdsnr) : "") + ours(l.delta_dsnr) +
              (any_paper ? src.Cell(l.paper_delta_dsnr) : "") + "</tr>";
    }
    body += "</tbody>";
    std::vector<std::string> head = {"jitter", "outcome", "n", "TDSNR [dB]"};
    if (any_paper) head.push_back("paper");
    head.push_back("FDSNR [dB]");
    if (any_paper) head.push_back("paper");
    head.push_back("ΔDSNR [dB]");
    if (any_paper) head.push_back("paper");
    h += src.Caption(std::string(AlgorithmTitle(ja.algorithm)) +
                     ": mean over runs ± 95% confidence interval, by jitter condition and "
                     "outcome (success: tracked in ≥ 50% of the in-view frames)") +
         Th(head) + body + "</table>\n";
    const RuleOfThumbTable& r = ja.rule;
    if (r.low_runs == 0) {
      h += "<p>Rule of thumb: no low-jitter runs for ΔDSNR<sub>0</sub>.</p>\n";
      continue;
    }
    const int total = r.tp + r.fp + r.fn + r.tn;
    h += "<p>" +
         Html("Rule of thumb (eq. 14): success predicted when ΔDSNR_x > 0.5 ΔDSNR_0; ΔDSNR_0 = " +
              Fmt("%.2f", r.delta_dsnr_0_db) + " dB, the mean over " + std::to_string(r.low_runs) +
              " low-jitter runs; over the " + std::to_string(total) +
              " other runs its accuracy is " +
              (total ? Fmt("%.1f%%", 100.0 * (r.tp + r.tn) / total) : std::string("-"))) +
         ".</p>\n<table class=\"rule\"><caption>Prediction against outcome (runs)"
         "</caption>" +
         Th({"", "tracked", "not tracked"}) + "<tbody><tr>" + Td("predicted success") +
         Td(std::to_string(r.tp), "num") + Td(std::to_string(r.fp), "num") + "</tr><tr>" +
         Td("predicted failure") + Td(std::to_string(r.fn), "num") +
         Td(std::to_string(r.tn), "num") + "</tr></tbody></table>\n";
  }
  return h;
}

std::string ClutterHtml(const ClutterSection& cs) {
  std::string body = "<tbody>";
  for (const ClutterLine& l : cs.lines) {
    body += "<tr>" + Td(ClutterLabel(l), "label") + Td(kAlgorithms[l.algorithm]) +
            Td(ThresholdsText(l.thresholds), "num") + Td(std::to_string(l.n), "num") +
            Td(Fmt("%.1f", l.observed_s), "num") + Td(RateText(l.above), "num") +
            Td(RateText(l.below), "num") + Td(RateText(l.birds), "num") +
            Td(RateText(l.total), "num") + "</tr>";
  }
  return "<table class=\"clutter\"><caption>" +
         Html(
             "False alarms per hour at the operational thresholds (η for the HMM, λ for "
             "Viterbi): off birds above and below the visible horizon, on birds, and all; "
             "rate [95% Poisson interval] (count)") +
         "</caption>" +
         Th({"part", "algorithm", "threshold", "runs", "observed [s]", "above horizon /h",
             "below horizon /h", "on birds /h", "all /h"}) +
         body + "</tbody></table>\n";
}

std::string StabilizationHtml(const StabilizationSection& ss) {
  auto stat = [](const Stat& st, bool ci = true) {
    return Td(st.n ? (ci ? MeanCiText(st) : Fmt("%.2f", st.mean)) : "-", "num");
  };
  std::vector<std::string> head = {"method",
                                   ss.by_part ? "part" : "jitter",
                                   "n",
                                   "residual motion RMS [px]",
                                   "estimate error RMS [px]",
                                   "no estimate"};
  for (const char* a : kAlgorithms) {
    head.push_back(std::string(a) + " tracked");
    head.push_back(std::string(a) + " tracking fraction");
    head.push_back(std::string(a) + " ΔDSNR [dB]");
  }
  std::string h =
      "<table class=\"stabilization\"><caption>" +
      Html(std::string("The compensation stage (stabilization.method, docs/stabilize.md) per "
                       "method and ") +
           (ss.by_part ? "part" : "jitter condition") +
           ": mean over runs ± 95% confidence interval. Residual motion: the inter-frame motion "
           "left in the compensated frames (stab_residual_rms_px); estimate error: of the "
           "stage's motion estimate against the truth (stab_error_rms_px); no estimate: the "
           "mean fraction of frames it gave none (stab_no_estimate_fraction); tracked: runs "
           "tracked in ≥ 50% of the in-view frames, of those run") +
      "</caption>" + Th(head) + "<tbody>";
  for (const StabilizationLine& l : ss.lines) {
    h += "<tr>" + Td(l.method, "label") + Td(l.condition, "label") +
         Td(std::to_string(l.n), "num") + stat(l.residual_rms_px) + stat(l.error_rms_px) +
         stat(l.no_estimate_fraction, false);
    for (int a = 0; a < 2; ++a) {
      h += Td(l.tracking[a].n ? std::to_string(l.tracked[a]) + "/" + std::to_string(l.tracking[a].n)
                              : "-",
              "num") +
           stat(l.tracking[a], false) + stat(l.delta_dsnr[a]);
    }
    h += "</tr>";
  }
  h += "</tbody></table>\n";
  if (ss.rules.empty()) return h;
  h += "<table class=\"rule\"><caption>" +
       Html(
           "Rule of thumb after compensation (eq. 14: success predicted when ΔDSNR_x > 0.5 "
           "ΔDSNR_0), over each method's runs of the moderate and extreme (non-low) "
           "conditions against their outcome (tracked in ≥ 50% of the in-view frames). "
           "ΔDSNR_0 two ways: own = the mean over the same method's low-jitter runs; "
           "uncompensated = the mean over the low-jitter runs without compensation (the "
           "levels part's low runs, which set no stabilization.method, and method none's "
           "low runs)") +
       "</caption>" +
       Th({"method", "algorithm", "runs", "own ΔDSNR_0 [dB] (low runs)", "TP", "FP", "FN", "TN",
           "accuracy", "uncompensated ΔDSNR_0 [dB] (low runs)", "TP", "FP", "FN", "TN",
           "accuracy"}) +
       "<tbody>";
  for (const StabilizationRule& r : ss.rules) {
    const RuleOfThumbTable& any = r.own.low_runs ? r.own : r.uncompensated;
    h += "<tr>" + Td(r.method, "label") + Td(kAlgorithms[r.algorithm]) +
         Td(std::to_string(any.tp + any.fp + any.fn + any.tn), "num");
    for (const RuleOfThumbTable* t : {&r.own, &r.uncompensated}) {
      if (t->low_runs == 0) {
        h += Td("no low-jitter runs") + Td("") + Td("") + Td("") + Td("") + Td("");
        continue;
      }
      h += Td(Fmt("%.2f", t->delta_dsnr_0_db) + " (" + std::to_string(t->low_runs) + ")", "num") +
           Td(std::to_string(t->tp), "num") + Td(std::to_string(t->fp), "num") +
           Td(std::to_string(t->fn), "num") + Td(std::to_string(t->tn), "num") +
           Td(Accuracy(*t), "num");
    }
    h += "</tr>";
  }
  return h + "</tbody></table>\n";
}

std::string GeometryHtml(const GeometrySection& gs) {
  bool any_paper = false, by_method = false;
  for (const auto& l : gs.lines) {
    any_paper |= l.paper_range.has_value();
    by_method |= !l.method.empty();
  }
  auto label = [&](const GeometryLine& l, const char* cls) {
    return Td(l.part, cls) + (by_method ? Td(l.method, cls) : "");
  };
  Sources src;
  std::string body = "<tbody>";
  for (const GeometryLine& l : gs.lines) {
    const auto& v = l.ranges;
    auto q = [&](double p) { return QuantileText(v, p); };
    body +=
        "<tr>" + label(l, "label") + Td(kAlgorithms[l.algorithm]) + Td(std::to_string(l.n), "num") +
        Td(Fmt("%.0f%%", v.empty() ? 0.0 : 100.0 * static_cast<double>(v.size()) / l.n), "num") +
        Td(q(0), "num") + Td(q(0.25), "num") + Td(q(0.5), "num") +
        (any_paper ? src.Cell(l.paper_range, "%.0f") : "") + Td(q(0.75), "num") + Td(q(1), "num") +
        Td(Fmt("%.0f%%", 100.0 * l.meets_12_5s / l.n), "num") + "</tr>";
  }
  body += "</tbody>";
  std::vector<std::string> head = {"part",    "algorithm", "n",         "detected",
                                   "min [m]", "p25 [m]",   "median [m]"};
  if (by_method) head.insert(head.begin() + 1, "stabilization.method");
  if (any_paper) head.push_back("paper");
  head.insert(head.end(), {"p75 [m]", "max [m]", "TTI ≥ 12.5 s"});
  std::string h = "<table class=\"geometry\">" +
                  src.Caption(
                      "Detection range (the first consistent detection: 10 successive "
                      "frames over the threshold, no false alarm) per part" +
                      std::string(by_method ? ", compensation method" : "") +
                      " and algorithm, quantiles over the detected runs" +
                      (any_paper ? "; paper: its figure beside the median of the runs its "
                                   "row selects"
                                 : "")) +
                  Th(head) + body + "</table>\n";
  if (gs.lines.empty()) return h;
  std::vector<std::string> ph = {"part", "algorithm"};
  if (by_method) ph.insert(ph.begin() + 1, "stabilization.method");
  for (const auto& [R, p] : gs.lines[0].probability) ph.push_back(Fmt("≥ %.0f m", R));
  h += "<table class=\"probability\"><caption>Probability of detection at range R or farther "
       "(over all runs of the part" +
       std::string(by_method ? " and method" : "") + ")</caption>" + Th(ph) + "<tbody>";
  for (const GeometryLine& l : gs.lines) {
    h += "<tr>" + label(l, nullptr) + Td(kAlgorithms[l.algorithm]);
    for (const auto& [R, p] : l.probability) h += Td(Fmt("%.2f", p), "num");
    h += "</tr>";
  }
  h += "</tbody></table>\n";
  std::vector<std::string> oh = {"part",    "algorithm",  "n",      "detected",
                                 "min [m]", "median [m]", "max [m]"};
  if (by_method) oh.insert(oh.begin() + 1, "stabilization.method");
  h += "<table class=\"operational\"><caption>Operational detection range: the threshold in "
       "use (η for the HMM, λ for Viterbi) is exceeded on 10 successive frames, each declared "
       "on the target (docs/metrics.md); quantiles over the runs that did</caption>" +
       Th(oh) + "<tbody>";
  for (const GeometryLine& l : gs.lines) {
    const auto& o = l.operational_ranges;
    auto q = [&](double p) { return QuantileText(o, p); };
    h += "<tr>" + label(l, "label") + Td(kAlgorithms[l.algorithm]) +
         Td(std::to_string(l.n), "num") +
         Td(Fmt("%.0f%%", 100.0 * static_cast<double>(o.size()) / l.n), "num") + Td(q(0), "num") +
         Td(q(0.5), "num") + Td(q(1), "num") + "</tr>";
  }
  h += "</tbody></table>\n";
  for (const GeometryAxis& axis : gs.axes) {
    std::vector<std::string> ah = {"part", "algorithm"};
    if (by_method) ah.insert(ah.begin() + 1, "stabilization.method");
    for (const std::string& v : axis.values) ah.push_back(AxisValueLabel(v));  // key: caption
    h +=
        "<table class=\"by-axis\"><caption>Detection range by " + Html(axis.key) +
        " (columns: its values): median over the detected runs [m], and detected / runs</caption>" +
        Th(ah) + "<tbody>";
    for (size_t i = 0; i < gs.lines.size(); ++i) {
      const GeometryLine& l = gs.lines[i];
      h += "<tr>" + label(l, "label") + Td(kAlgorithms[l.algorithm]);
      for (const RangeByValue& c : axis.cells[i]) h += Td(RangeCell(c), "num");
      h += "</tr>";
    }
    h += "</tbody></table>\n";
  }
  return h;
}

std::string TargetValueMeaning(const std::string& v) {
  if (v == "peak")
    return "peak: P_T is the highest filter output over the target pixels (the counterpart of "
           "P_F, the highest non-target value)";
  if (v == "mean") return "mean: P_T is the mean filter output over the target pixels";
  return v;
}

std::string DefinitionHtml(const Report& rep) {
  std::string h = "<section id=\"study\"><h2>The study</h2>\n";
  if (!rep.description.empty()) h += "<p class=\"description\">" + Html(rep.description) + "</p>\n";
  const StudyDefinition& d = rep.study;
  int failed = 0;
  for (const auto& row : rep.all) failed += !row.ok();
  h += "<table class=\"definition\"><tbody>";
  auto kv = [&](const std::string& k, const std::string& v) {
    h += "<tr><th>" + Html(k) + "</th>" + Td(v) + "</tr>";
  };
  kv("sweep file", rep.sweep_file.empty() ? "-" : rep.sweep_file);
  kv("results", rep.dir + "/results.csv: " + std::to_string(rep.all.size()) + " of " +
                    std::to_string(rep.cases) + " cases (" + std::to_string(rep.ok.rows.size()) +
                    " ok, " + std::to_string(failed) + " failed)");
  if (d.spec) {
    kv("seeds", "case i runs with seed DeriveSeed(" + std::to_string(d.spec->seed) +
                    ", i); every draw of the case comes from its seed");
  }
  h += "</tbody></table>\n";
  if (!d.spec) {
    h += "<p class=\"warning\">" + Html("The study's definition is not available: " + d.error) +
         "</p>\n";
  } else {
    if (d.changed)
      h += "<p class=\"warning\">The sweep file or a base scenario has changed since this sweep "
           "ran (its hash is not the manifest's): the definition below is today's.</p>\n";
    // One column per part: a study has a few parts, each with long settings.
    std::vector<std::string> head = {""};
    std::vector<std::string> rows[8];
    const char* names[8] = {"cases",
                            "runs per grid point",
                            "base scenario",
                            "set and varied",
                            "frames per run",
                            "P_T (eval.target_value)",
                            "jitter model (the first case's)",
                            "jitter settings (the first case's)"};
    for (const StudyPart& p : d.parts) {
      head.push_back("part " + p.name);
      std::string varied;
      for (const auto& v : p.varied) varied += (varied.empty() ? "" : "<br>") + Html(v);
      int lo = -1, hi = -1;
      for (const auto& row : rep.ok.rows) {
        if (row.part != p.name) continue;
        lo = lo < 0 ? row.frames : std::min(lo, row.frames);
        hi = std::max(hi, row.frames);
      }
      std::string frames = p.max_frames > 0    ? "at most " + std::to_string(p.max_frames)
                           : p.max_frames == 0 ? std::string("the whole engagement")
                                               : std::string("-");
      if (lo >= 0)
        frames += "; ran " + std::to_string(lo) + (hi != lo ? "-" + std::to_string(hi) : "");
      rows[0].push_back(Td(std::to_string(p.cases) + " (cases " + std::to_string(p.first_case) +
                           "-" + std::to_string(p.first_case + p.cases - 1) + ")"));
      rows[1].push_back(Td(std::to_string(p.repetitions)));
      rows[2].push_back(Td(p.base));
      rows[3].push_back("<td class=\"yaml\">" + varied + "</td>");
      rows[4].push_back(Td(frames));
      rows[5].push_back(Td(TargetValueMeaning(p.target_value)));
      rows[6].push_back(Td(p.jitter_model));
      rows[7].push_back(Td(p.jitter, "yaml"));
    }
    h += "<table class=\"parts\"><caption>The parts of the study: the base scenario, what each "
         "part sets and varies, and the settings its cases ran with</caption>" +
         Th(head) + "<tbody>";
    for (int i = 0; i < 8; ++i) {
      h += "<tr><th>" + Html(names[i]) + "</th>";
      for (const auto& c : rows[i]) h += c;
      h += "</tr>";
    }
    h += "</tbody></table>\n";
  }
  h += "<details><summary>Every case's seed</summary><table class=\"seeds\">" +
       Th({"case", "part", "seed", "status"}) + "<tbody>";
  for (const auto& row : rep.all) {
    h += "<tr>" + Td(std::to_string(row.index), "num") + Td(row.part) +
         Td(std::to_string(row.seed), "num") + Td(row.ok() ? "ok" : "failed: " + row.error) +
         "</tr>";
  }
  h += "</tbody></table></details>\n</section>\n";
  return h;
}

// What a plot of report_plots.py shows, from its file name.
std::string PlotCaption(const std::string& stem) {
  std::string base = stem, note;
  for (const char* v : {"_mean", "_peak"}) {
    if (base.size() > std::strlen(v) &&
        base.compare(base.size() - std::strlen(v), std::string::npos, v) == 0) {
      note = std::string(" (P_T = ") + (v + 1) + ")";
      base.resize(base.size() - std::strlen(v));
    }
  }
  std::string c;
  if (base == "delta_dsnr_by_level")
    c = "Mean ΔDSNR per jitter level, one panel per algorithm, with 95% confidence intervals; "
        "dashed: the rule of thumb's 0.5·ΔDSNR_0; black markers: the paper's figures "
        "(Tables I and II), where the study file gives them";
  else if (base == "jitter_magnitude")
    c = "Custom jitter of m px/frame: mean ΔDSNR per algorithm with 95% confidence intervals, "
        "and the mean tracking fraction of both algorithms";
  else if (base == "detection_range")
    c = "Detection range per part (and stabilization.method, where the study varies it) and "
        "algorithm (box: quartiles, whiskers: 1.5 IQR) over the detected runs; black markers: "
        "the paper's figures, where the study file gives them";
  else if (base == "tracking_vs_residual")
    c = "Tracking against the motion left after compensation (stab_residual_rms_px), one panel "
        "per algorithm: small points one run each, large markers the mean per method and "
        "jitter condition (or part), one colour per stabilization.method";
  else if (base == "detection_probability")
    c = "Probability of a consistent detection at range R or farther, per part (and "
        "stabilization.method, where the study varies it) and algorithm";
  else
    c = stem;
  return c + note;
}

}  // namespace

std::string ReportHtml(const Report& rep, const std::vector<std::string>& pngs) {
  std::string html =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>daasim report " +
      Html(rep.name) +
      "</title><style>"
      "body{font-family:sans-serif;margin:2em auto;max-width:75em;padding:0 1em;color:#222;"
      "line-height:1.4}"
      "table{border-collapse:collapse;margin:0.5em 0 1.5em}"
      "th,td{border:1px solid #ccc;padding:0.25em 0.6em;vertical-align:top}"
      "thead th{background:#eef2f7}tbody th{background:#f7f7f7;text-align:left}"
      "td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}"
      "td.paper{background:#fff8e6;text-align:right;white-space:nowrap}"
      "td.yaml{font-family:monospace;font-size:0.85em}td.label{white-space:nowrap}"
      "table.parts{width:100%;table-layout:fixed}table.parts td{overflow-wrap:anywhere}"
      "table.parts thead th:first-child{width:11em}"
      "caption{caption-side:top;text-align:left;padding:0.3em 0;font-size:0.95em}"
      ".src,.note{color:#555;font-size:0.85em}.warning{color:#a40}"
      "figure{margin:1em 0 2em}figure img{max-width:100%;display:block}"
      "figcaption{font-size:0.95em;color:#333;margin-top:0.3em}"
      "pre{background:#f4f4f4;padding:1em;overflow-x:auto}"
      "</style></head><body>\n<h1>daasim report: " +
      Html(rep.name) + "</h1>\n" + DefinitionHtml(rep);
  html += "<section id=\"results\"><h2>Results</h2>\n";
  for (const ReportGroup& g : rep.groups) {
    const char* h = "h3";
    if (!g.target_value.empty()) {
      html += "<h3>" + Html(TargetValueMeaning(g.target_value)) + "</h3>\n";
      h = "h4";
    }
    if (!g.jitter.algorithms.empty()) {
      html += std::string("<") + h + ">Jitter study (the paper's Tables I and II)</" + h + ">\n" +
              JitterHtml(g.jitter);
    }
    if (!g.stabilization.lines.empty()) {
      html += std::string("<") + h + ">Compensation (stabilisation stage)</" + h + ">\n" +
              StabilizationHtml(g.stabilization);
    }
    if (g.clutter && !g.clutter->lines.empty()) {
      html += std::string("<") + h + ">What clutter costs</" + h + ">\n" + ClutterHtml(*g.clutter);
    }
    if (g.geometry) {
      html += std::string("<") + h + ">Detection range</" + h + ">\n" + GeometryHtml(*g.geometry);
    }
  }
  html += "</section>\n";
  if (!pngs.empty()) html += "<section id=\"plots\"><h2>Plots</h2>\n";
  for (const auto& png : pngs) {
    const std::string caption = PlotCaption(fs::path(png).stem().string());
    html += "<figure><img class=\"plot\" alt=\"" + Html(caption) +
            "\" src=\"data:image/png;base64," + Base64(ReadAll(png)) + "\"><figcaption>" +
            Html(caption) + "</figcaption></figure>\n";
  }
  if (!pngs.empty()) html += "</section>\n";
  html += "<details><summary>The text report (report.txt)</summary><pre>" + Html(rep.text) +
          "</pre></details>\n";
  // Once loaded, the page records how many images decoded and how many tables have header
  // cells and rows, as the browser parsed them (checked in headless Chromium).
  html +=
      "<script>window.addEventListener('load',function(){var n=0,t=0;"
      "document.querySelectorAll('img').forEach(function(i){if(i.complete&&i.naturalWidth>0)n++;});"
      "document.querySelectorAll('table').forEach(function(x){"
      "if(x.querySelector('th')&&x.querySelector('tbody tr td'))t++;});"
      "document.body.setAttribute('data-plots-loaded',String(n));"
      "document.body.setAttribute('data-tables',String(t));});</script>\n";
  html += "</body></html>\n";
  return html;
}

}  // namespace daasim::study
