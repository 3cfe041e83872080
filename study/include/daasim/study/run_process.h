#pragma once
// Runs a program without a shell (posix_spawnp), so that no path or argument is ever
// parsed as shell syntax. Local to study/ until core has one (the lead unifies them).

#include <string>
#include <vector>

namespace daasim::study {

// Runs argv[0] (searched in PATH when it has no '/') with argv, its stdout and stderr
// written to `output_path`, and waits for it. Returns its exit status, 128 + the signal
// that ended it, or -1 when it could not be started.
int RunProcess(const std::vector<std::string>& argv, const std::string& output_path);

}  // namespace daasim::study
