#pragma once
// Running another program without a shell: arguments reach it exactly as given, so no
// path or value needs quoting.

#include <string>
#include <vector>

namespace daasim {

struct ProcessResult {
  int exit_code = -1;  // the program's exit status; -1 when a signal ended it
  int signal = 0;      // the signal that ended it, or 0
  std::string output;  // its stdout and stderr together (when captured)
  bool ok() const { return exit_code == 0; }
};

// Runs argv[0] (looked up on PATH unless it holds a '/') with the arguments argv and
// waits for it. Its stdin is /dev/null; its stdout and stderr are ours, or with
// `capture_output` collected in ProcessResult::output. Throws daasim::Error naming the
// program when it cannot be started (not found, not executable).
ProcessResult RunProcess(const std::vector<std::string>& argv, bool capture_output = false);

// True while a process with this id exists (kill(pid, 0) does not fail with ESRCH).
bool ProcessExists(long long pid);

}  // namespace daasim
