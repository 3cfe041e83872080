// daasim report DIR: the tables of a sweep on stdout (study/report.h), PNG plots through
// matplotlib, and one self-contained HTML page (plots embedded as base64) in DIR/report/.

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "daasim/app/cli.h"
#include "daasim/app/commands.h"
#include "daasim/core/error.h"
#include "daasim/core/files.h"
#include "daasim/core/process.h"
#include "daasim/study/report.h"
#include "daasim/study/results_log.h"
#include "report_plots_script.h"  // generated from app/plots/report_plots.py

namespace daasim::app {
namespace fs = std::filesystem;
namespace {

// Runs the embedded plotting script on `rows_csv` for the report's `sections` ("jitter",
// "stabilization", "geometry", "daa", comma-separated); returns the PNGs it wrote (none after one
// warning line on stderr when python3-matplotlib is missing).
std::vector<std::string> MakePlots(const std::string& rows_csv, const std::string& out_dir,
                                   const std::string& sections, const std::string& paper_csv,
                                   const std::string& daa_csv) {
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::vector<std::string> pngs;
  std::string last;
  try {
    const ProcessResult r = RunProcess(
        {python, "-c", kReportPlotsScript, rows_csv, out_dir, sections, paper_csv, daa_csv}, true);
    std::istringstream lines(r.output);
    for (std::string l; std::getline(lines, l);) {
      if (l.size() > 4 && l.substr(l.size() - 4) == ".png" && fs::exists(l)) pngs.push_back(l);
      if (!l.empty()) last = l;
    }
    if (!r.ok() && last.empty()) {
      last = r.signal ? "killed by signal " + std::to_string(r.signal)
                      : "exit status " + std::to_string(r.exit_code);
    }
    if (r.ok()) return pngs;
  } catch (const Error& e) {
    last = e.what();
  }
  std::fprintf(stderr, "daasim: warning: report plots not made (python3-matplotlib): %s\n",
               last.c_str());
  return pngs;
}

}  // namespace

int ReportCommand(const std::vector<std::string>& args) {
  const std::string cmd = "daasim report";
  const std::vector<FlagSpec> flags = {{"--no-plots", "", "tables only (no PNGs, no HTML images)"},
                                       {"--help", "", "show this help"}};
  const ParsedArgs a = ParseArgs(cmd, args, flags, 0, 1);
  if (a.Has("--help") || a.positional().empty()) {
    // --help on stdout (exit 0); a missing argument gets the usage on stderr (exit 2).
    std::fprintf(a.Has("--help") ? stdout : stderr, "%s", Usage(cmd, "SWEEP_DIR", flags).c_str());
    return a.Has("--help") ? 0 : 2;
  }
  const std::string dir = a.positional()[0];
  const study::Report report = study::MakeReport(study::ReadSweepResults(dir, false));
  std::printf("%s", report.text.c_str());

  const std::string out = (fs::path(dir) / "report").string();
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out, ec))
    throw Error("cannot create the report folder" + (ec ? ": " + ec.message() : std::string()), "",
                out);
  // Plots of an earlier report of this folder would be left beside the new page.
  for (const auto& f : fs::directory_iterator(out, ec)) {
    if (f.path().extension() == ".png" && !fs::remove(f.path(), ec))
      throw Error("cannot remove an earlier report's plot: " + ec.message(), "", f.path());
  }
  if (ec) throw Error("cannot read the report folder: " + ec.message(), "", out);
  std::vector<std::string> pngs;
  if (!a.Has("--no-plots") && !report.ok.rows.empty()) {
    // The script reads the rows as read here: torn lines dropped, defaults filled in.
    const std::string rows_csv = (fs::path(out) / ".ok_rows.csv").string();
    WriteFileAtomically(rows_csv, study::RowsCsv(report.ok));
    // The paper's figures that the study file gives, as markers.
    const std::string paper_csv = (fs::path(out) / ".paper_marks.csv").string();
    WriteFileAtomically(paper_csv, study::PaperMarksCsv(report));
    const std::string daa_csv = (fs::path(out) / ".daa_ratios.csv").string();
    WriteFileAtomically(daa_csv, study::DaaRatiosCsv(report));
    pngs = MakePlots(rows_csv, out,
                     std::string(report.jitter_section ? "jitter," : "") +
                         (report.stabilization_section ? "stabilization," : "") +
                         (report.geometry_section ? "geometry," : "") +
                         (report.daa_section ? "daa" : ""),
                     paper_csv, daa_csv);
    fs::remove(rows_csv, ec);
    fs::remove(paper_csv, ec);
    fs::remove(daa_csv, ec);
  }
  WriteFileAtomically((fs::path(out) / "report.txt").string(), report.text);
  WriteFileAtomically((fs::path(out) / "index.html").string(), study::ReportHtml(report, pngs));
  std::printf("\n  report: %s/index.html (%zu plots)\n", out.c_str(), pngs.size());
  return 0;
}

}  // namespace daasim::app
