// daasim report DIR: the tables of a sweep on stdout (the paper's Table I/II shape by
// jitter level and outcome, the rule of thumb as a confusion matrix, detection-range
// distributions per geometry), PNG plots through matplotlib, and one self-contained HTML
// page (plots embedded as base64) in DIR/report/.

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "daasim/app/cli.h"
#include "daasim/app/commands.h"
#include "daasim/app/sweep_results.h"
#include "daasim/core/error.h"
#include "daasim/core/files.h"
#include "daasim/eval/metrics.h"
#include "report_plots_script.h"  // generated from app/plots/report_plots.py

namespace daasim::app {
namespace fs = std::filesystem;
namespace {

using Row = std::map<std::string, std::string>;
const char* const kAlgos[] = {"hmm", "viterbi"};

std::optional<double> Num(const Row& r, const std::string& key) {
  const auto it = r.find(key);
  if (it == r.end() || it->second.empty()) return std::nullopt;
  try {
    return std::stod(it->second);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

struct Stat {
  int n = 0;
  double mean = 0, ci = 0;
};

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

std::string Fmt(const char* f, double a, double b = 0) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, a, b);
  return buf;
}

double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * (static_cast<double>(v.size()) - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

// The jitter condition of a row: the level, or "custom m px" for the magnitude sweep.
std::string Condition(const Row& r) {
  const auto level = r.find("jitter.level");
  std::string c = level == r.end() ? "" : level->second;
  if (c == "custom") {
    if (auto m = Num(r, "jitter.max_px")) c = "custom " + Fmt("%g", *m) + " px";
  }
  return c;
}

bool Tracked(const Row& r, const std::string& a) {
  return Num(r, a + "_tracking_fraction").value_or(0) >= 0.5;
}

std::string JitterTables(const std::vector<Row>& rows) {
  std::string s;
  std::vector<std::string> conditions;
  for (const auto& r : rows) {
    const std::string c = Condition(r);
    if (!c.empty() && std::find(conditions.begin(), conditions.end(), c) == conditions.end())
      conditions.push_back(c);
  }
  if (conditions.empty()) return s;
  s += "Jitter study (the paper's Tables I/II): mean over runs, +- 95% confidence interval; "
       "outcome: tracked in >= 50% of in-view frames\n";
  for (const char* a : kAlgos) {
    if (!Num(rows[0], std::string(a) + "_mean_tdsnr_db")) continue;
    s += std::string("  ") + a + "\n";
    char buf[300];
    std::snprintf(buf, sizeof(buf), "    %-16s %-8s %4s %18s %18s %18s\n", "jitter", "outcome", "n",
                  "TDSNR [dB]", "FDSNR [dB]", "dDSNR [dB]");
    s += buf;
    for (const auto& c : conditions) {
      for (const bool ok : {true, false}) {
        std::vector<double> t, f, d;
        for (const auto& r : rows) {
          if (Condition(r) != c || Tracked(r, a) != ok) continue;
          t.push_back(Num(r, std::string(a) + "_mean_tdsnr_db").value_or(NAN));
          f.push_back(Num(r, std::string(a) + "_mean_fdsnr_db").value_or(NAN));
          d.push_back(Num(r, std::string(a) + "_mean_delta_dsnr_db").value_or(NAN));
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
    // Rule of thumb (eq. 14): success predicted when dDSNR_x > 0.5 dDSNR_0, dDSNR_0 the
    // low-jitter mean.
    std::vector<double> low;
    for (const auto& r : rows) {
      if (Condition(r) == "low")
        low.push_back(Num(r, std::string(a) + "_mean_delta_dsnr_db").value_or(NAN));
    }
    if (low.empty()) {
      s += "    rule of thumb: no low-jitter runs for dDSNR_0\n";
      continue;
    }
    const double d0 = MeanCi(low).mean;
    int tp = 0, fp = 0, fn = 0, tn = 0;
    for (const auto& r : rows) {
      if (Condition(r).empty() || Condition(r) == "low") continue;
      const bool predicted = eval::RuleOfThumbPredictsSuccess(
          Num(r, std::string(a) + "_mean_delta_dsnr_db").value_or(NAN), d0);
      const bool actual = Tracked(r, a);
      (predicted ? (actual ? tp : fp) : (actual ? fn : tn))++;
    }
    const int total = tp + fp + fn + tn;
    std::snprintf(buf, sizeof(buf),
                  "    rule of thumb dDSNR_x > 0.5 dDSNR_0 (dDSNR_0 = %.2f dB, %zu low-jitter "
                  "runs), %d other runs:\n"
                  "                          tracked   not tracked\n"
                  "      predicted success   %7d   %11d\n"
                  "      predicted failure   %7d   %11d\n"
                  "      accuracy %s\n",
                  d0, low.size(), total, tp, fp, fn, tn,
                  total ? Fmt("%.1f%%", 100.0 * (tp + tn) / total).c_str() : "-");
    s += buf;
  }
  return s;
}

std::string GeometryTables(const std::vector<Row>& rows) {
  std::vector<std::string> parts;
  for (const auto& r : rows) {
    if (std::find(parts.begin(), parts.end(), r.at("part")) == parts.end())
      parts.push_back(r.at("part"));
  }
  std::string s = "Detection (consistent detection in the paper's sense) per part and algorithm\n";
  char buf[300];
  std::snprintf(buf, sizeof(buf), "  %-14s %-8s %4s %9s %8s %8s %8s %8s %8s %12s\n", "part", "algo",
                "n", "detected", "min [m]", "p25", "median", "p75", "max", ">=12.5 s TTI");
  s += buf;
  std::string prob = "Probability of detection at range R or farther\n";
  for (const auto& p : parts) {
    for (const char* a : kAlgos) {
      std::vector<double> range;
      int n = 0, rule = 0;
      for (const auto& r : rows) {
        if (r.at("part") != p) continue;
        if (!r.count(std::string(a) + "_consistent_detection") ||
            r.at(std::string(a) + "_consistent_detection").empty())
          continue;
        ++n;
        if (auto d = Num(r, std::string(a) + "_detection_range_m")) range.push_back(*d);
        if (r.at(std::string(a) + "_meets_12_5s_rule") == "1") ++rule;
      }
      if (n == 0) continue;
      if (range.empty()) {
        std::snprintf(buf, sizeof(buf), "  %-14s %-8s %4d %8.0f%% %8s %8s %8s %8s %8s %11.0f%%\n",
                      p.c_str(), a, n, 0.0, "-", "-", "-", "-", "-", 0.0);
      } else {
        std::snprintf(buf, sizeof(buf),
                      "  %-14s %-8s %4d %8.0f%% %8.0f %8.0f %8.0f %8.0f %8.0f %11.0f%%\n",
                      p.c_str(), a, n, 100.0 * static_cast<double>(range.size()) / n,
                      Quantile(range, 0), Quantile(range, 0.25), Quantile(range, 0.5),
                      Quantile(range, 0.75), Quantile(range, 1), 100.0 * rule / n);
      }
      s += buf;
      prob += "  " + p + " " + a + ":";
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

constexpr const char* kTargetValueKey = "eval.target_value";

// A part that does not set eval.target_value leaves its cell empty: it ran with the
// default, and is reported (and plotted) under that value.
void FillDefaultTargetValue(std::vector<Row>* rows) {
  for (Row& r : *rows) {
    auto v = r.find(kTargetValueKey);
    if (v != r.end() && v->second.empty())
      v->second = eval::TargetValueName(eval::EvalConfig{}.target_value);
  }
}

// A sweep may vary eval.target_value (P_T as the target pixels' peak or mean). ΔDSNR of
// the two definitions must not be pooled, and each case is there once per value, so the
// tables are made per value: {value, rows} groups, or one group with an empty value when
// the sweep does not vary it.
std::vector<std::pair<std::string, std::vector<Row>>> ByTargetValue(const std::vector<Row>& rows) {
  std::vector<std::pair<std::string, std::vector<Row>>> groups;
  for (const Row& r : rows) {
    const auto v = r.find(kTargetValueKey);
    if (v == r.end()) return {{"", rows}};
    auto g = std::find_if(groups.begin(), groups.end(),
                          [&](const auto& group) { return group.first == v->second; });
    if (g == groups.end()) g = groups.insert(groups.end(), {v->second, {}});
    g->second.push_back(r);
  }
  if (groups.size() < 2) return {{"", rows}};
  return groups;
}

// The rows as CSV (header first) for the plotting script.
void WriteRows(const std::vector<std::string>& columns, const std::vector<Row>& rows,
               const std::string& path) {
  std::ofstream f(path);
  for (size_t c = 0; c < columns.size(); ++c) f << (c ? "," : "") << CsvCell(columns[c]);
  f << "\n";
  for (const Row& r : rows) {
    for (size_t c = 0; c < columns.size(); ++c) f << (c ? "," : "") << CsvCell(r.at(columns[c]));
    f << "\n";
  }
}

// Runs the embedded plotting script on `results` (a CSV of the ok rows) for the report's
// `sections` ("jitter", "geometry", comma-separated); returns the PNGs it wrote (none
// after one warning line on stderr when python3-matplotlib is missing).
std::vector<std::string> MakePlots(const std::string& results, const std::string& out_dir,
                                   const std::string& sections) {
  const std::string script =
      (fs::temp_directory_path() / ("daasim-report-" + std::to_string(::getpid()) + ".py"))
          .string();
  std::ofstream(script) << kReportPlotsScript;
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const std::string log = script + ".log";
  const int status = std::system(
      (python + " '" + script + "' '" + results + "' '" + out_dir + "' '" + sections + "' > '" +
       log + "' 2>&1")
          .c_str());
  std::vector<std::string> pngs;
  std::istringstream lines(ReadAll(log));
  for (std::string l; std::getline(lines, l);) {
    if (l.size() > 4 && l.substr(l.size() - 4) == ".png" && fs::exists(l)) pngs.push_back(l);
  }
  if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string last;
    std::istringstream all(ReadAll(log));
    for (std::string l; std::getline(all, l);) {
      if (!l.empty()) last = l;
    }
    std::fprintf(stderr, "daasim: warning: report plots not made (python3-matplotlib): %s\n",
                 last.c_str());
  }
  std::remove(script.c_str());
  std::remove(log.c_str());
  return pngs;
}

}  // namespace

int ReportCommand(const std::vector<std::string>& args) {
  const std::string cmd = "daasim report";
  const std::vector<FlagSpec> flags = {{"--no-plots", "", "tables only (no PNGs, no HTML images)"},
                                       {"--help", "", "show this help"}};
  const ParsedArgs a = ParseArgs(cmd, args, flags, 0, 1);
  if (a.Has("--help") || a.positional().empty()) {
    std::printf("%s", Usage(cmd, "SWEEP_DIR", flags).c_str());
    return a.Has("--help") ? 0 : 2;
  }
  const std::string dir = a.positional()[0];
  const SweepResults r = ReadSweepResults(dir, false);
  if (r.columns.empty()) throw Error("no results yet (results.csv is missing or empty)", "", dir);
  std::vector<Row> ok;
  int failed = 0;
  for (const auto& [i, line] : r.rows) {
    Row row = RowCells(r, line);
    if (row["status"] == "ok") {
      ok.push_back(std::move(row));
    } else {
      ++failed;
    }
  }
  const int cases = r.manifest.value("cases", 0);
  std::string text = "daasim report " + r.manifest.value("name", std::string("?")) + ": " +
                     std::to_string(r.rows.size()) + " of " + std::to_string(cases) + " cases (" +
                     std::to_string(ok.size()) + " ok, " + std::to_string(failed) + " failed)\n\n";
  // Sections: the jitter tables where the rows have jitter levels; the geometry tables
  // where the sweep varies the engagement or the intruder, or has no jitter levels.
  bool jitter_section = false, geometry_section = false;
  for (const auto& c : r.columns)
    geometry_section |= c.rfind("engagement.", 0) == 0 || c.rfind("intruder.", 0) == 0;
  FillDefaultTargetValue(&ok);
  for (const auto& [value, rows] : ByTargetValue(ok)) {
    if (!value.empty()) text += "P_T = " + value + " (" + kTargetValueKey + ")\n";
    const std::string jitter = JitterTables(rows);
    if (!jitter.empty()) text += jitter + "\n";
    jitter_section |= !jitter.empty();
    if (geometry_section || jitter.empty()) text += GeometryTables(rows);
  }
  geometry_section |= !jitter_section;
  std::printf("%s", text.c_str());

  const std::string out = (fs::path(dir) / "report").string();
  fs::create_directories(out);
  std::vector<std::string> pngs;
  // Plots of an earlier report of this folder would be left beside the new page.
  for (const auto& f : fs::directory_iterator(out)) {
    if (f.path().extension() == ".png") fs::remove(f.path());
  }
  if (!a.Has("--no-plots") && !ok.empty()) {
    // The script reads the rows as read here: torn lines dropped, defaults filled in.
    const std::string rows_csv = (fs::path(out) / ".ok_rows.csv").string();
    WriteRows(r.columns, ok, rows_csv);
    pngs = MakePlots(rows_csv, out,
                     std::string(jitter_section ? "jitter," : "") + (geometry_section ? "geometry" : ""));
    fs::remove(rows_csv);
  }
  std::string html =
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>daasim report " +
      Html(r.manifest.value("name", std::string())) +
      "</title><style>body{font-family:sans-serif;margin:2em}pre{background:#f4f4f4;padding:1em}"
      "img{max-width:100%;display:block;margin:1em 0}</style></head><body>\n<h1>daasim report: " +
      Html(r.manifest.value("name", std::string())) + "</h1>\n<pre>" + Html(text) + "</pre>\n";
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
  WriteFileAtomically((fs::path(out) / "report.txt").string(), text);
  WriteFileAtomically((fs::path(out) / "index.html").string(), html);
  std::printf("\n  report: %s/index.html (%zu plots)\n", out.c_str(), pngs.size());
  return 0;
}

}  // namespace daasim::app
