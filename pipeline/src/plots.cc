#include "daasim/pipeline/plots.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "run_plots_script.h"  // generated from app/plots/run_plots.py

namespace daasim::pipeline {

const char* RunPlotsScript() { return kRunPlotsScript; }

bool MakeRunPlots(const std::string& run_dir) {
  const std::string script =
      (std::filesystem::temp_directory_path() / ("daasim-plots-" + std::to_string(::getpid()) + ".py"))
          .string();
  {
    std::ofstream f(script);
    f << kRunPlotsScript;
  }
  // Debian's interpreter has python3-matplotlib; a python3 earlier on PATH (pyenv, conda)
  // may not.
  const std::string python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const std::string cmd = python + " '" + script + "' '" + run_dir + "' > '" + script + ".log' 2>&1";
  const int status = std::system(cmd.c_str());
  const bool ok = status != -1 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (!ok) {
    std::string last;
    std::ifstream log(script + ".log");
    for (std::string line; std::getline(log, line);) {
      if (!line.empty()) last = line;
    }
    std::fprintf(stderr, "daasim: warning: plots not made (python3-matplotlib): %s\n", last.c_str());
  }
  std::remove(script.c_str());
  std::remove((script + ".log").c_str());
  return ok;
}

}  // namespace daasim::pipeline
