#pragma once
// One sweep case run through the pipeline. The only file of study/ that knows RunScenario
// (case_runner.cc).

#include <optional>
#include <string>

#include "daasim/scenarios/sweep.h"
#include "daasim/study/results_row.h"

namespace daasim::study {

struct CaseSettings {
  std::string dir;  // the sweep folder
  bool detail = false;
  bool pipelined = false;
};

struct CaseOutcome {
  std::optional<ResultRow> row;  // empty: interrupted, not recorded
  int frames = 0;
  double wall_s = 0;
};

// Runs case `index`. A case that throws gives a "failed" row; a --detail output that
// cannot be written is no result of the case: it throws daasim::Error, which stops the
// sweep.
CaseOutcome RunCase(const scenarios::SweepSpec& spec, int index, const CaseSettings& settings);

}  // namespace daasim::study
