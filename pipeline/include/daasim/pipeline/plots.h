#pragma once
// PNG plots of a run, drawn by python3-matplotlib from the run's CSV and JSON files. The
// plotting script (app/plots/run_plots.py) is embedded in the binary, so it works from
// any folder; a plotting failure is reported on stderr but does not fail the run.

#include <string>

namespace daasim::pipeline {

// Writes statistic_vs_range.png, delta_dsnr_vs_time.png and image_track.png into
// `run_dir`. Returns false (after one line on stderr) when python3/matplotlib failed.
bool MakeRunPlots(const std::string& run_dir);

}  // namespace daasim::pipeline
