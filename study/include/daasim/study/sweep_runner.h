#pragma once
// Sweeps of a base scenario: the cases run on worker threads, over MPI ranks (when started
// by mpirun/srun) or as job-array shards, each committed to results.csv as it finishes so
// that nothing is lost; --resume finishes a folder, MergeSweeps joins shard folders.

#include <functional>
#include <string>
#include <vector>

#include "daasim/scenarios/sweep.h"

namespace daasim::study {

struct Shard {
  int k = 1, n = 1;  // 1-based k of n
  bool Owns(int i) const { return i % n == k - 1; }
  std::string Text() const { return n == 1 ? "" : std::to_string(k) + "/" + std::to_string(n); }
};
// "K/N"; throws daasim::Error naming --shard.
Shard ParseShard(const std::string& s);

// The results header of a sweep (manifest.json's "header", results.csv's first line).
std::string ResultsHeader(const scenarios::SweepSpec& spec);

struct SweepOptions {
  std::string dir;
  int workers = 0;  // 0: every core, or 1 per rank under MPI
  Shard shard;
  bool resume = false;
  bool detail = false;  // each case's run outputs under DIR/cases/NNNN/
  bool pipelined = false;
  bool progress = false;  // a progress bar on stderr
};

// What a sweep is about to do (for the start line).
struct SweepPlan {
  int cases = 0, done_before = 0, to_run = 0;
  int workers = 0;  // threads of rank 0 plus one per other rank
  int ranks = 1;
};

struct SweepOutcome {
  int rank = 0;                   // > 0: an MPI worker rank (it commits nothing and prints nothing)
  bool failed_elsewhere = false;  // rank > 0 only: rank 0 could not open the folder
  bool interrupted = false;       // SIGINT/SIGTERM: finish with --resume
  SweepPlan plan;
  int done = 0, ok = 0, failed = 0;
  long frames = 0;
  double wall_s = 0;  // the whole run
  double case_s = 0;  // Σ over cases of each case's own wall time
};

// Opens options.dir (fresh, or with resume: checked to hold this sweep, torn line and stale
// cases/NNNN.partial-PID folders removed) and runs the cases it lacks. A case that fails
// is a result (a "failed" row); a file that cannot be written is not: the sweep stops with
// a daasim::Error and leaves the unrecorded cases to --resume. `on_start` is called on
// rank 0 once the folder is open.
SweepOutcome RunSweep(const scenarios::SweepSpec& spec, const SweepOptions& options,
                      const std::function<void(const SweepPlan&)>& on_start = {});

// Joins the results of shard folders of one sweep into `out` (results.csv in case order,
// timing.csv, sweep.yaml, manifest.json). Throws daasim::Error when the folders are of
// different sweeps, a case is missing or present twice, or `out` cannot be written.
// Returns the number of cases.
int MergeSweeps(const std::vector<std::string>& dirs, const std::string& out);

}  // namespace daasim::study
