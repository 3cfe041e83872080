#pragma once
// A sweep's results folder: manifest.json (which sweep, how many cases, which shard),
// sweep.yaml (a copy of the sweep file), results.csv (one line per finished case, in
// completion order, each appended with one write() and fsync'd) and timing.csv.
// One reader for `daasim sweep --resume`, `daasim merge` and `daasim report`.

#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "daasim/study/results_row.h"

namespace daasim::study {

struct SweepResults {
  std::string dir;
  nlohmann::json manifest;
  std::string header;                   // results.csv's first line; empty: none yet
  std::optional<ResultsSchema> schema;  // from the header
  std::map<int, ResultRow> rows;        // case index -> its row
  std::vector<int> duplicates;          // case indices seen more than once
  size_t torn_bytes = 0;                // bytes after the last complete line
  int cases() const { return manifest.value("cases", 0); }
};

// Reads DIR/manifest.json and DIR/results.csv, every row checked (ResultsSchema::ParseRow,
// a case index below the manifest's case count, the header the manifest's). A torn last
// line (no newline) is left out and counted in torn_bytes; with `repair`, the file is
// truncated to its last complete line. Throws daasim::Error naming file:line for anything
// else that is wrong.
SweepResults ReadSweepResults(const std::string& dir, bool repair);

// A file appended one whole line per write(); with `sync`, fsync'd before Append returns.
// A failed write (a full disk) throws daasim::Error and leaves the file as it was.
class AppendLog {
 public:
  AppendLog(const std::string& path, bool sync);
  ~AppendLog();
  AppendLog(const AppendLog&) = delete;
  AppendLog& operator=(const AppendLog&) = delete;
  void Append(const std::string& line);  // thread-safe; `line` without '\n'
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  bool sync_;
  int fd_ = -1;
  std::mutex mutex_;
};

// "3, 7-9, 12" for an ascending list of case indices (at most `limit` items shown).
std::string FormatCaseList(const std::vector<int>& cases, size_t limit = 20);

}  // namespace daasim::study
