#pragma once
// A one-line progress bar on stderr, drawn only when stderr is a terminal.

#include <chrono>
#include <string>

namespace daasim {

class ProgressBar {
 public:
  // total < 0: unknown length (shows a count and rate only).
  ProgressBar(std::string label, int total, bool enabled);
  ~ProgressBar();
  void Update(int done);
  void Finish();
  // True when stderr is a terminal and the user did not ask for quiet.
  static bool ShouldShow(bool quiet);

 private:
  std::string label_;
  int total_;
  bool enabled_, finished_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace daasim
