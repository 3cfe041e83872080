// daasim: the command line. Only this file catches daasim::Error.
// Exit status: 0 done, 2 bad input (daasim::Error, or a filesystem error on a path the
// user gave), 1 internal error (a bug), 130 interrupted.

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <opencv2/core/utils/logger.hpp>
#include <string>
#include <vector>

#include "daasim/app/commands.h"
#include "daasim/core/error.h"
#include "daasim/core/suggest.h"
#include "daasim/core/version.h"

namespace {

struct Command {
  const char* name;
  int (*run)(const std::vector<std::string>&);
  const char* help;
};

const Command kCommands[] = {
    {"run", daasim::app::RunCommand,
     "simulate, render, detect and score one engagement (no argument: the paper's engagement 1)"},
    {"render", daasim::app::RenderCommand, "render one frame of a scenario to PNG"},
    {"train", daasim::app::TrainCommand, "train the HMM likelihood table from rendered scenarios"},
    {"calibrate", daasim::app::CalibrateCommand,
     "pick operational thresholds for a false-alarm rate on target-free frames"},
    {"sweep", daasim::app::SweepCommand,
     "Monte Carlo / grid sweep of a base scenario (threads, MPI, shards)"},
    {"merge", daasim::app::MergeCommand, "merge the results of sweep shards"},
    {"report", daasim::app::ReportCommand, "tables, plots and an HTML page from a sweep's results"},
    {"export", daasim::app::ExportCommand,
     "write a scenario's frames and ground truth for other detectors"},
    {"score", daasim::app::ScoreCommand, "score someone's detections against exported truth"},
    {"fit-sensor", daasim::app::FitSensorCommand,
     "fit the closed loop's parametric sensor model on image-in-the-loop runs"},
    {"schema", daasim::app::SchemaCommand, "print a complete scenario file with every default"},
    {"detect", daasim::app::DetectCommand,
     "run the CMO + HMM / Viterbi detector on a video, a folder of frames or --synthetic"},
};

void PrintHelp() {
  std::printf("daasim %s: synthetic collision scenarios with the detector in the loop\n\n",
              daasim::Version());
  std::printf("usage: daasim COMMAND [args] (daasim COMMAND --help for its flags)\n\n");
  for (const auto& c : kCommands) std::printf("  %-10s %s\n", c.name, c.help);
}

// "path[ -> path2]: cannot create directories: Too many levels of symbolic links", from
// libstdc++'s "filesystem error: <what>: <reason> [path1] [path2]".
std::string FilesystemErrorLine(const std::filesystem::filesystem_error& e) {
  std::string what = e.what();
  const std::string prefix = "filesystem error: ";
  if (what.rfind(prefix, 0) == 0) what.erase(0, prefix.size());
  std::string where;
  for (const auto* p : {&e.path1(), &e.path2()}) {
    if (p->empty()) continue;
    const std::string tail = " [" + p->string() + "]";
    const size_t at = what.rfind(tail);
    if (at != std::string::npos) what.erase(at, tail.size());
    where += (where.empty() ? "" : " -> ") + p->string();
  }
  return daasim::Error(what, "", where).what();
}

}  // namespace

int main(int argc, char** argv) {
  // Bad input gets one line from us, not FFmpeg's or OpenCV's own log lines.
  ::setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0);  // AV_LOG_QUIET
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    PrintHelp();
    return args.empty() ? 2 : 0;
  }
  if (args[0] == "--version") {
    std::printf("daasim %s\n", daasim::Version());
    return 0;
  }
  try {
    std::vector<std::string> names;
    for (const auto& c : kCommands) {
      names.push_back(c.name);
      if (args[0] == c.name) return c.run({args.begin() + 1, args.end()});
    }
    throw daasim::Error(
        "unknown command" + daasim::DidYouMean(args[0], names) + "; run 'daasim --help'", args[0],
        "daasim");
  } catch (const daasim::Error& e) {
    std::fprintf(stderr, "daasim: error: %s\n", e.what());
    return 2;
  } catch (const std::filesystem::filesystem_error& e) {
    // A path that cannot be used (a symlink loop, /proc, no permission) is the input's
    // fault, not ours: one line naming the path(s), like daasim::Error.
    std::fprintf(stderr, "daasim: error: %s\n", FilesystemErrorLine(e).c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "daasim: internal error: %s\n", e.what());
    return 1;
  }
}
