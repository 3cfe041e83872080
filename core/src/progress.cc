#include "daasim/core/progress.h"

#include <unistd.h>

#include <cstdio>

namespace daasim {

ProgressBar::ProgressBar(std::string label, int total, bool enabled)
    : label_(std::move(label)),
      total_(total),
      enabled_(enabled),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

ProgressBar::~ProgressBar() { Finish(); }

bool ProgressBar::ShouldShow(bool quiet) { return !quiet && ::isatty(STDERR_FILENO); }

void ProgressBar::Update(int done) {
  if (!enabled_ || finished_) return;
  const auto now = std::chrono::steady_clock::now();
  if (done != total_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  const double elapsed_s = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed_s > 0 ? done / elapsed_s : 0;
  if (total_ > 0) {
    const int width = 30;
    const int filled = static_cast<int>(static_cast<long>(width) * done / total_);
    std::string bar(filled, '#');
    bar.resize(width, '.');
    const double left_s = rate > 0 ? (total_ - done) / rate : 0;
    std::fprintf(stderr, "\r%s [%s] %d/%d %.1f/s, %.0f s left ", label_.c_str(), bar.c_str(), done,
                 total_, rate, left_s);
  } else {
    std::fprintf(stderr, "\r%s %d done, %.1f/s ", label_.c_str(), done, rate);
  }
  std::fflush(stderr);
}

void ProgressBar::Finish() {
  if (!enabled_ || finished_) return;
  finished_ = true;
  std::fprintf(stderr, "\n");
}

}  // namespace daasim
