#include "daasim/study/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "daasim/core/error.h"
#include "daasim/eval/metrics.h"

namespace daasim::study {
namespace fs = std::filesystem;
namespace {

constexpr const char* kTargetValueKey = "eval.target_value";

std::string Fmt(const char* f, double a, double b = 0) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, a, b);
  return buf;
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

RuleOfThumbTable RuleOfThumb(const ReportRows& r, int a) {
  RuleOfThumbTable t;
  std::vector<double> low;
  for (const auto& row : r.rows) {
    if (Condition(r.schema, row) == "low")
      low.push_back(Figure(row, a, &AlgorithmFigures::mean_delta_dsnr_db));
  }
  t.low_runs = static_cast<int>(low.size());
  if (low.empty()) return t;
  t.delta_dsnr_0_db = MeanCi(low).mean;
  for (const auto& row : r.rows) {
    const std::string c = Condition(r.schema, row);
    if (c.empty() || c == "low") continue;
    const bool predicted = eval::RuleOfThumbPredictsSuccess(
        Figure(row, a, &AlgorithmFigures::mean_delta_dsnr_db), t.delta_dsnr_0_db);
    const bool actual = Tracked(row, a);
    ++(predicted ? (actual ? t.tp : t.fp) : (actual ? t.fn : t.tn));
  }
  return t;
}

std::string JitterTables(const ReportRows& r) {
  std::string s;
  std::vector<std::string> conditions;
  for (const auto& row : r.rows) {
    const std::string c = Condition(r.schema, row);
    if (!c.empty() && std::find(conditions.begin(), conditions.end(), c) == conditions.end())
      conditions.push_back(c);
  }
  if (conditions.empty()) return s;
  s += "Jitter study (the paper's Tables I/II): mean over runs, +- 95% confidence interval; "
       "outcome: tracked in >= 50% of in-view frames\n";
  for (int a = 0; a < static_cast<int>(std::size(kAlgorithms)); ++a) {
    if (!Algo(r.rows[0], a)) continue;
    s += std::string("  ") + kAlgorithms[a] + "\n";
    char buf[300];
    std::snprintf(buf, sizeof(buf), "    %-16s %-8s %4s %18s %18s %18s\n", "jitter", "outcome", "n",
                  "TDSNR [dB]", "FDSNR [dB]", "dDSNR [dB]");
    s += buf;
    for (const auto& c : conditions) {
      for (const bool ok : {true, false}) {
        std::vector<double> t, f, d;
        for (const auto& row : r.rows) {
          if (Condition(r.schema, row) != c || Tracked(row, a) != ok) continue;
          t.push_back(Figure(row, a, &AlgorithmFigures::mean_tdsnr_db));
          f.push_back(Figure(row, a, &AlgorithmFigures::mean_fdsnr_db));
          d.push_back(Figure(row, a, &AlgorithmFigures::mean_delta_dsnr_db));
        }
        if (t.empty()) continue;
        const Stat st = MeanCi(t), sf = MeanCi(f), sd = MeanCi(d);
        std::snprintf(buf, sizeof(buf),
                      "    %-16s %-8s %4d %10.2f +- %-5.2f %10.2f +- %-5.2f %10.2f +- %-5.2f\n",
                      c.c_str(), ok ? "success" : "failure", st.n, st.mean, st.ci, sf.mean, sf.ci,
                      sd.mean, sd.ci);
        s += buf;
      }
    }
    const RuleOfThumbTable rule = RuleOfThumb(r, a);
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

std::string GeometryTables(const ReportRows& r) {
  std::vector<std::string> parts;
  for (const auto& row : r.rows) {
    if (std::find(parts.begin(), parts.end(), row.part) == parts.end()) parts.push_back(row.part);
  }
  std::string s = "Detection (consistent detection in the paper's sense) per part and algorithm\n";
  char buf[300];
  std::snprintf(buf, sizeof(buf), "  %-14s %-8s %4s %9s %8s %8s %8s %8s %8s %12s\n", "part", "algo",
                "n", "detected", "min [m]", "p25", "median", "p75", "max", ">=12.5 s TTI");
  s += buf;
  std::string prob = "Probability of detection at range R or farther\n";
  for (const auto& p : parts) {
    for (int a = 0; a < static_cast<int>(std::size(kAlgorithms)); ++a) {
      const char* name = kAlgorithms[a];
      std::vector<double> range;
      int n = 0, rule = 0;
      for (const auto& row : r.rows) {
        if (row.part != p || !Algo(row, a)) continue;
        ++n;
        if (Algo(row, a)->detection_range_m) range.push_back(*Algo(row, a)->detection_range_m);
        if (Algo(row, a)->meets_12_5s_rule) ++rule;
      }
      if (n == 0) continue;
      if (range.empty()) {
        std::snprintf(buf, sizeof(buf), "  %-14s %-8s %4d %8.0f%% %8s %8s %8s %8s %8s %11.0f%%\n",
                      p.c_str(), name, n, 0.0, "-", "-", "-", "-", "-", 0.0);
      } else {
        std::snprintf(buf, sizeof(buf),
                      "  %-14s %-8s %4d %8.0f%% %8.0f %8.0f %8.0f %8.0f %8.0f %11.0f%%\n",
                      p.c_str(), name, n, 100.0 * static_cast<double>(range.size()) / n,
                      Quantile(range, 0), Quantile(range, 0.25), Quantile(range, 0.5),
                      Quantile(range, 0.75), Quantile(range, 1), 100.0 * rule / n);
      }
      s += buf;
      prob += "  " + p + " " + name + ":";
      for (double R : {250.0, 500.0, 750.0, 1000.0, 1500.0, 2000.0, 3000.0}) {
        const auto k = std::count_if(range.begin(), range.end(), [R](double x) { return x >= R; });
        prob += Fmt(" %.0f m %.2f", R, static_cast<double>(k) / n);
        prob += ",";
      }
      prob.pop_back();
      prob += "\n";
    }
  }
  return s + prob;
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

Report MakeReport(const SweepResults& results) {
  if (!results.schema)
    throw Error("no results yet (results.csv is missing or empty)", "", results.dir);
  Report rep;
  rep.name = results.manifest.value("name", std::string("?"));
  rep.ok.schema = *results.schema;
  int failed = 0;
  for (const auto& [i, row] : results.rows) {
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
  rep.text = "daasim report " + rep.name + ": " + std::to_string(results.rows.size()) + " of " +
             std::to_string(results.cases()) + " cases (" + std::to_string(rep.ok.rows.size()) +
             " ok, " + std::to_string(failed) + " failed)\n\n";
  // Sections: the jitter tables where the rows have jitter levels; the geometry tables
  // where the sweep varies the engagement or the intruder, or has no jitter levels.
  for (const auto& c : rep.ok.schema.varied())
    rep.geometry_section |= c.rfind("engagement.", 0) == 0 || c.rfind("intruder.", 0) == 0;
  for (const auto& [value, rows] : ByTargetValue(rep.ok)) {
    if (!value.empty()) rep.text += "P_T = " + value + " (" + kTargetValueKey + ")\n";
    const std::string jitter = JitterTables(rows);
    if (!jitter.empty()) rep.text += jitter + "\n";
    rep.jitter_section |= !jitter.empty();
    if (rep.geometry_section || jitter.empty()) rep.text += GeometryTables(rows);
  }
  rep.geometry_section |= !rep.jitter_section;
  return rep;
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

std::string ReportHtml(const std::string& name, const std::string& text,
                       const std::vector<std::string>& pngs) {
  std::string html =
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>daasim report " + Html(name) +
      "</title><style>body{font-family:sans-serif;margin:2em}pre{background:#f4f4f4;padding:1em}"
      "img{max-width:100%;display:block;margin:1em 0}</style></head><body>\n<h1>daasim report: " +
      Html(name) + "</h1>\n<pre>" + Html(text) + "</pre>\n";
  for (const auto& png : pngs) {
    html += "<h2>" + Html(fs::path(png).stem().string()) + "</h2>\n<img class=\"plot\" alt=\"" +
            Html(fs::path(png).stem().string()) + "\" src=\"data:image/png;base64," +
            Base64(ReadAll(png)) + "\">\n";
  }
  // Once loaded, the page records how many plots decoded (checked in headless Chromium).
  html +=
      "<script>window.addEventListener('load',function(){var n=0;"
      "document.querySelectorAll('img.plot').forEach(function(i){if(i.complete&&i.naturalWidth>0)n+"
      "+;});"
      "document.body.setAttribute('data-plots-loaded',String(n));});</script>\n";
  html += "</body></html>\n";
  return html;
}

}  // namespace daasim::study
