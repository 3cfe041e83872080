#include "daasim/app/sweep_results.h"

#include <fcntl.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "daasim/core/error.h"

namespace daasim::app {
namespace fs = std::filesystem;

std::string CsvCell(const std::string& in) {
  std::string s = in;
  for (char& ch : s) {
    if (ch == '\n' || ch == '\r') ch = ' ';
  }
  if (s.find_first_of(",\"") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) {
    if (ch == '"') q += '"';
    q += ch;
  }
  return q + "\"";
}

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::string cur;
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted) {
      if (ch == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          cur += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        cur += ch;
      }
    } else if (ch == '"') {
      quoted = true;
    } else if (ch == ',') {
      cells.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  cells.push_back(cur);
  return cells;
}

SweepResults ReadSweepResults(const std::string& dir, bool repair) {
  SweepResults r;
  const std::string manifest_path = (fs::path(dir) / "manifest.json").string();
  {
    std::ifstream f(manifest_path);
    if (!f) throw Error("not a sweep folder (no manifest.json)", "", dir);
    try {
      r.manifest = nlohmann::json::parse(f);
    } catch (const nlohmann::json::exception& e) {
      throw Error(std::string("manifest is not valid JSON: ") + e.what(), "", manifest_path);
    }
  }
  const int cases = r.manifest.value("cases", -1);
  const std::string path = (fs::path(dir) / "results.csv").string();
  std::ifstream f(path, std::ios::binary);
  if (!f) return r;  // nothing finished yet
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  size_t pos = 0, good_end = 0;
  bool first = true;
  while (pos < text.size()) {
    const size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) break;  // torn: no newline
    const std::string line = text.substr(pos, nl - pos);
    if (first) {
      r.header = line;
      r.columns = SplitCsvLine(line);
      first = false;
    } else {
      const auto cells = SplitCsvLine(line);
      int index = -1;
      try {
        size_t used = 0;
        index = std::stoi(cells.at(0), &used);
        if (used != cells[0].size()) index = -1;
      } catch (const std::exception&) {
        index = -1;
      }
      const bool ok =
          cells.size() == r.columns.size() && index >= 0 && (cases < 0 || index < cases);
      if (!ok) {
        if (nl + 1 == text.size()) break;  // a damaged last line: treated as torn
        throw Error("damaged results line " + std::to_string(r.rows.size() + 2), line.substr(0, 60),
                    path);
      }
      if (!r.rows.emplace(index, line).second) r.duplicates.push_back(index);
    }
    pos = nl + 1;
    good_end = pos;
  }
  r.torn_bytes = text.size() - good_end;
  if (repair && r.torn_bytes > 0) {
    if (::truncate(path.c_str(), static_cast<off_t>(good_end)) != 0) {
      throw Error("cannot truncate the torn last line", "", path);
    }
  }
  return r;
}

std::map<std::string, std::string> RowCells(const SweepResults& r, const std::string& line) {
  std::map<std::string, std::string> m;
  const auto cells = SplitCsvLine(line);
  for (size_t i = 0; i < r.columns.size() && i < cells.size(); ++i) m[r.columns[i]] = cells[i];
  return m;
}

std::string FormatCaseList(const std::vector<int>& cases, size_t limit) {
  std::string s;
  size_t shown = 0;
  for (size_t i = 0; i < cases.size();) {
    size_t j = i;
    while (j + 1 < cases.size() && cases[j + 1] == cases[j] + 1) ++j;
    if (shown == limit) {
      s += ", ...";
      break;
    }
    if (!s.empty()) s += ", ";
    s += std::to_string(cases[i]);
    if (j > i) {
      s += '-';
      s += std::to_string(cases[j]);
    }
    ++shown;
    i = j + 1;
  }
  return s;
}

}  // namespace daasim::app
