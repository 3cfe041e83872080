// MergeSweeps: the shard folders of one sweep joined into one folder.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "daasim/core/error.h"
#include "daasim/core/files.h"
#include "daasim/study/results_log.h"
#include "daasim/study/sweep_runner.h"

namespace daasim::study {
namespace fs = std::filesystem;

int MergeSweeps(const std::vector<std::string>& dirs, const std::string& out) {
  const std::string cmd = "daasim merge";
  if (dirs.empty()) throw Error("no shard folders to merge", "", cmd);
  std::vector<SweepResults> parts;
  for (const auto& dir : dirs) parts.push_back(ReadSweepResults(dir, false));
  const nlohmann::json& m0 = parts[0].manifest;
  std::map<int, const ResultRow*> rows;
  std::vector<int> twice;
  for (size_t p = 0; p < parts.size(); ++p) {
    for (const char* key : {"sweep_hash", "cases", "header", "software_version"}) {
      if (parts[p].manifest.value(key, nlohmann::json()) != m0.value(key, nlohmann::json())) {
        throw Error(std::string("shard folders are of different sweeps (manifest ") + key +
                        " differs from " + dirs[0] + ")",
                    "", dirs[p]);
      }
    }
    for (int d : parts[p].duplicates) twice.push_back(d);
    for (const auto& [i, row] : parts[p].rows) {
      if (!rows.emplace(i, &row).second) twice.push_back(i);
    }
  }
  const int cases = parts[0].cases();
  std::vector<int> missing;
  for (int i = 0; i < cases; ++i) {
    if (!rows.count(i)) missing.push_back(i);
  }
  std::sort(twice.begin(), twice.end());
  twice.erase(std::unique(twice.begin(), twice.end()), twice.end());
  if (!twice.empty()) {
    throw Error("cases present more than once: " + FormatCaseList(twice),
                std::to_string(twice.size()) + " cases", cmd);
  }
  if (!missing.empty()) {
    throw Error(std::to_string(missing.size()) + " of " + std::to_string(cases) +
                    " cases missing: " + FormatCaseList(missing) +
                    " (run their shards, or finish them with --resume)",
                "", cmd);
  }
  const ResultsSchema schema =
      parts[0].schema ? *parts[0].schema : ResultsSchema::FromHeader(m0.value("header", ""), cmd);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out, ec))
    throw Error("cannot create the merged folder" + (ec ? ": " + ec.message() : std::string()), "",
                out);
  if (fs::exists(fs::path(out) / "manifest.json", ec))
    throw Error("folder already holds a sweep", "", out);
  std::string text = schema.Header() + "\n";
  for (const auto& [i, row] : rows) text += schema.FormatRow(*row) + "\n";
  WriteFileAtomically((fs::path(out) / "results.csv").string(), text);
  std::string timing = "case,rank,worker,frames,wall_s\n";
  for (const auto& dir : dirs) {
    std::ifstream f(fs::path(dir) / "timing.csv");
    std::string line;
    std::getline(f, line);
    while (std::getline(f, line)) timing += line + "\n";
  }
  WriteFileAtomically((fs::path(out) / "timing.csv").string(), timing);
  {
    std::ifstream f(fs::path(dirs[0]) / "sweep.yaml", std::ios::binary);
    std::stringstream s;
    s << f.rdbuf();
    WriteFileAtomically((fs::path(out) / "sweep.yaml").string(), s.str());
  }
  nlohmann::json m = m0;
  m["shard"] = "";
  m["merged_from"] = dirs;
  WriteFileAtomically((fs::path(out) / "manifest.json").string(), m.dump(2) + "\n");
  return cases;
}

}  // namespace daasim::study
