#include "daasim/pipeline/plots.h"

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "daasim/core/error.h"
#include "daasim/core/process.h"
#include "run_plots_script.h"  // generated from app/plots/run_plots.py

namespace daasim::pipeline {

bool MakeRunPlots(const std::string& run_dir) {
  // Debian's interpreter has python3-matplotlib; a python3 earlier on PATH (pyenv, conda)
  // may not. The script goes in as `-c` text: no temporary file to leave behind.
  const std::string python =
      std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::string problem;
  try {
    const ProcessResult r = RunProcess({python, "-c", kRunPlotsScript, run_dir}, true);
    if (r.ok()) return true;
    std::istringstream lines(r.output);
    for (std::string line; std::getline(lines, line);) {
      if (!line.empty()) problem = line;
    }
    if (problem.empty()) {
      problem = r.signal ? "killed by signal " + std::to_string(r.signal)
                         : "exit status " + std::to_string(r.exit_code);
    }
  } catch (const Error& e) {
    problem = e.what();
  }
  std::fprintf(stderr, "daasim: warning: plots not made (python3-matplotlib): %s\n",
               problem.c_str());
  return false;
}

}  // namespace daasim::pipeline
