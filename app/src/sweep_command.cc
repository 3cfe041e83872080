// daasim sweep / merge: the command lines of the sweep runner in study/ (sweep_runner.h).

#include <cstdio>
#include <filesystem>
#include <string>

#include "daasim/app/cli.h"
#include "daasim/app/commands.h"
#include "daasim/core/error.h"
#include "daasim/core/interrupt.h"
#include "daasim/core/progress.h"
#include "daasim/scenarios/sweep.h"
#include "daasim/study/results_row.h"
#include "daasim/study/sweep_runner.h"

namespace daasim::app {
namespace {

const std::vector<FlagSpec>& SweepFlags() {
  static const std::vector<FlagSpec> flags = {
      {"--out", "DIR", "output folder (default out/<sweep name>)"},
      {"--workers", "N", "cases run at once (default: all cores; under MPI: 1 per rank)"},
      {"--resume", "", "finish the sweep in --out: skip the cases already in results.csv"},
      {"--shard", "K/N", "run only cases i with i % N == K-1 (K is 1-based; job arrays)"},
      {"--case", "I", "with --emit-scenario: the case to print"},
      {"--emit-scenario", "", "print case I's scenario file (rerun it with daasim run)"},
      {"--list", "", "print the number of cases and each case's seed and values, then exit"},
      {"--detail", "", "write each case's run outputs under DIR/cases/NNNN/"},
      {"--pipelined", "", "run each case's render and detector stages on two threads"},
      {"--quiet", "", "no progress bar"},
      {"--help", "", "show this help"},
  };
  return flags;
}

// --help on stdout (exit 0); a missing argument gets the usage on stderr (exit 2).
int PrintUsage(bool help, const std::string& text) {
  std::fprintf(help ? stdout : stderr, "%s", text.c_str());
  return help ? 0 : 2;
}

}  // namespace

int SweepCommand(const std::vector<std::string>& args) {
  const std::string cmd = "daasim sweep";
  const ParsedArgs a = ParseArgs(cmd, args, SweepFlags(), 0, 1);
  if (a.Has("--help") || a.positional().empty()) {
    return PrintUsage(a.Has("--help"),
                      Usage(cmd, "SWEEP.yaml", SweepFlags()) +
                          "Sweep files: docs/scaling.md and scenarios/studies/; results.csv: one "
                          "line per case.\n");
  }
  const scenarios::SweepSpec spec = scenarios::LoadSweepFile(a.positional()[0]);
  const int n = spec.NumCases();
  if (a.Has("--emit-scenario") || a.Has("--case")) {
    if (!a.Has("--emit-scenario") || !a.Has("--case")) {
      throw Error("--case and --emit-scenario go together", "", "daasim sweep");
    }
    const int i = a.GetInt("--case", 0, 0, n - 1);
    std::printf("%s", scenarios::EmitCaseScenario(spec, scenarios::ExpandCase(spec, i)).c_str());
    return 0;
  }
  if (a.Has("--list")) {
    std::printf("%s: %d cases\ncase,part,seed", spec.name.c_str(), n);
    for (const auto& c : spec.columns) std::printf(",%s", study::CsvCell(c).c_str());
    std::printf("\n");
    for (int i = 0; i < n; ++i) {
      const auto c = scenarios::ExpandCase(spec, i);
      std::printf("%d,%s,%llu", i, spec.parts[static_cast<size_t>(c.part)].name.c_str(),
                  static_cast<unsigned long long>(c.seed));
      for (const auto& v : c.values) std::printf(",%s", study::CsvCell(v).c_str());
      std::printf("\n");
    }
    return 0;
  }
  study::SweepOptions options;
  options.shard = a.Has("--shard") ? study::ParseShard(*a.Get("--shard")) : study::Shard{};
  options.dir = a.GetString("--out", "out/" + spec.name);
  options.workers = a.Has("--workers") ? a.GetInt("--workers", 1, 1, 4096) : 0;
  options.resume = a.Has("--resume");
  options.detail = a.Has("--detail");
  options.pipelined = a.Has("--pipelined");
  const bool quiet = a.Has("--quiet");
  options.progress = ProgressBar::ShouldShow(quiet);
  InstallInterruptHandler();

  const study::SweepOutcome o = study::RunSweep(spec, options, [&](const study::SweepPlan& p) {
    if (quiet) return;
    const std::string shard_text =
        options.shard.n > 1 ? " (shard " + options.shard.Text() + ")" : "";
    const std::string ranks_text =
        p.ranks > 1 ? " over " + std::to_string(p.ranks) + " MPI ranks" : "";
    std::fprintf(stderr,
                 "daasim sweep %s: %d cases%s, %d done before, %d to run on %d worker%s%s\n",
                 spec.name.c_str(), p.cases, shard_text.c_str(), p.done_before, p.to_run, p.workers,
                 p.workers == 1 ? "" : "s", ranks_text.c_str());
  });
  if (o.failed_elsewhere) return 2;  // rank 0 printed the error
  if (o.rank > 0) return o.interrupted ? kInterruptedExitCode : 0;
  if (o.interrupted) {
    std::fprintf(stderr,
                 "daasim sweep: interrupted after %d of %d cases; finish with --resume --out %s\n",
                 o.done, o.plan.to_run, options.dir.c_str());
    return kInterruptedExitCode;
  }
  std::printf("daasim sweep %s: %d cases run (%d ok, %d failed) in %.1f s", spec.name.c_str(),
              o.done, o.ok, o.failed, o.wall_s);
  if (o.done > 0 && o.wall_s > 0) {
    std::printf(", %.0f cases/h, %.1f frames/s (%.1f per worker)", 3600.0 * o.done / o.wall_s,
                o.frames / o.wall_s, o.case_s > 0 ? o.frames / o.case_s : 0.0);
  }
  std::printf("\n  results: %s\n",
              (std::filesystem::path(options.dir) / "results.csv").string().c_str());
  return 0;
}

int MergeCommand(const std::vector<std::string>& args) {
  const std::string cmd = "daasim merge";
  const std::vector<FlagSpec> flags = {{"--out", "DIR", "the merged sweep folder (required)"},
                                       {"--help", "", "show this help"}};
  const ParsedArgs a = ParseArgs(cmd, args, flags, 0, 1000000);
  if (a.Has("--help") || a.positional().empty())
    return PrintUsage(a.Has("--help"), Usage(cmd, "SHARD_DIR...", flags));
  const auto out = a.Get("--out");
  if (!out) throw Error("--out DIR is required", "", cmd);
  const int cases = study::MergeSweeps(a.positional(), *out);
  std::printf("daasim merge: %d cases from %zu folders -> %s/results.csv\n", cases,
              a.positional().size(), out->c_str());
  return 0;
}

}  // namespace daasim::app
