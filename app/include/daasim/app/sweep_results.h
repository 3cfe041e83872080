#pragma once
// A sweep's results folder: manifest.json (which sweep, how many cases, which shard),
// sweep.yaml (a copy of the sweep file), results.csv (one line per finished case, in
// completion order, each appended with one write() and fsync'd) and timing.csv.
// Shared by `daasim sweep`, `daasim merge` and `daasim report`.

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace daasim::app {

// RFC 4180 cells: quoted when they hold a comma, quote or line break (line breaks are
// written as spaces so that every row is one line).
std::string CsvCell(const std::string& s);
std::vector<std::string> SplitCsvLine(const std::string& line);

struct SweepResults {
  nlohmann::json manifest;
  std::string header;                // results.csv's first line
  std::vector<std::string> columns;  // header split
  std::map<int, std::string> rows;   // case index -> its line (without '\n')
  std::vector<int> duplicates;       // case indices seen more than once
  size_t torn_bytes = 0;             // bytes after the last complete line
};

// Reads DIR/manifest.json and DIR/results.csv. A torn last line (no newline; or not
// parseable) is left out and counted in torn_bytes; with `repair`, the file is truncated
// to its last complete line. Throws daasim::Error for a missing or malformed folder.
SweepResults ReadSweepResults(const std::string& dir, bool repair);

// One results row as a map column -> cell.
std::map<std::string, std::string> RowCells(const SweepResults& r, const std::string& line);

// "3, 7-9, 12" for an ascending list of case indices (at most `limit` items shown).
std::string FormatCaseList(const std::vector<int>& cases, size_t limit = 20);

}  // namespace daasim::app
