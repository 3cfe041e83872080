#include "daasim/core/output_dir.h"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <set>
#include <sstream>
#include <vector>

#include "daasim/core/error.h"
#include "daasim/core/files.h"

namespace daasim {
namespace fs = std::filesystem;
namespace {

constexpr const char* kForeignFiles =
    "holds files daasim did not write; choose another --out or pass --force";

// Every entry under `dir` as a path relative to it, folders with a trailing '/', sorted;
// symbolic links are listed, not followed. False when the folder cannot be read whole.
bool ListEntries(const fs::path& dir, std::vector<std::string>* entries) {
  std::error_code ec;
  fs::recursive_directory_iterator it(dir, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    std::string rel = it->path().lexically_relative(dir).generic_string();
    if (rel == kOutputMarker) continue;
    if (it->is_directory(ec) && !it->is_symlink(ec)) rel += '/';
    entries->push_back(rel);
  }
  std::sort(entries->begin(), entries->end());
  return !ec;
}

// True when replacing `dir` loses nothing but an earlier daasim output: it is empty, or
// its marker lists everything in it.
bool HoldsOnlyDaasimOutput(const fs::path& dir) {
  std::vector<std::string> entries;
  if (!ListEntries(dir, &entries)) return false;
  std::error_code ec;
  const bool marked = fs::is_regular_file(dir / kOutputMarker, ec);
  if (!marked) return entries.empty();
  std::string marker;
  try {
    marker = ReadFile((dir / kOutputMarker).string());
  } catch (const Error&) {
    return false;
  }
  std::set<std::string> listed;
  std::istringstream lines(marker);
  for (std::string line; std::getline(lines, line);) {
    if (!line.empty() && line[0] != '#') listed.insert(line);
  }
  return std::all_of(entries.begin(), entries.end(),
                     [&](const std::string& e) { return listed.count(e) > 0; });
}

}  // namespace

StagedOutputDir::StagedOutputDir(std::string final_dir, bool force)
    : final_dir_(std::move(final_dir)), force_(force) {
  DAASIM_REQUIRE(!final_dir_.empty(), "--out", "", "output folder name is empty");
  while (final_dir_.size() > 1 && final_dir_.back() == '/') final_dir_.pop_back();
  std::error_code ec;
  const bool exists = fs::exists(final_dir_, ec);
  if (exists && !fs::is_directory(final_dir_, ec)) {
    throw Error("exists and is not a folder", "", final_dir_);
  }
  if (exists && !force_ && !HoldsOnlyDaasimOutput(final_dir_)) {
    throw Error(kForeignFiles, "", final_dir_);
  }
  const fs::path parent = fs::absolute(final_dir_).parent_path();
  fs::create_directories(parent, ec);
  if (ec) throw Error("cannot create folder: " + ec.message(), "", parent.string());
  // Leftovers of killed runs: a staging folder, or an old output a Commit had moved aside.
  RemoveStaleSiblings(final_dir_, ".partial-");
  RemoveStaleSiblings(final_dir_, ".old-");
  staging_dir_ = final_dir_ + ".partial-" + std::to_string(::getpid());
  fs::remove_all(staging_dir_, ec);
  fs::create_directories(staging_dir_, ec);
  if (ec) throw Error("cannot create output folder: " + ec.message(), "", staging_dir_);
}

StagedOutputDir::~StagedOutputDir() {
  if (committed_ || keep_staging_) return;
  std::error_code ec;
  fs::remove_all(staging_dir_, ec);
}

std::string StagedOutputDir::Path(const std::string& relative) const {
  const fs::path p = fs::path(staging_dir_) / relative;
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);
  if (ec) throw Error("cannot create folder: " + ec.message(), "", p.parent_path().string());
  return p.string();
}

void StagedOutputDir::Commit() {
  std::error_code ec;
  const bool exists = fs::exists(final_dir_, ec);
  if (exists && !force_ && !HoldsOnlyDaasimOutput(final_dir_)) {
    keep_staging_ = true;
    throw Error(std::string(kForeignFiles) + " (they appeared during the run; its outputs are in " +
                    staging_dir_ + ")",
                "", final_dir_);
  }
  std::vector<std::string> entries;
  if (!ListEntries(staging_dir_, &entries)) {
    throw Error("cannot list the staged outputs", "", staging_dir_);
  }
  std::string marker =
      "# daasim output folder: a later daasim run may replace it while it holds only these\n";
  for (const std::string& e : entries) marker += e + '\n';
  WriteFileAtomically((fs::path(staging_dir_) / kOutputMarker).string(), marker);

  const std::string old = final_dir_ + ".old-" + std::to_string(::getpid());
  if (exists) {
    fs::rename(final_dir_, old, ec);
    if (ec) throw Error("cannot replace the old output: " + ec.message(), "", final_dir_);
  }
  fs::rename(staging_dir_, final_dir_, ec);
  if (ec) {
    std::error_code restore_ec;
    if (exists) fs::rename(old, final_dir_, restore_ec);
    throw Error("cannot move outputs into place: " + ec.message(), "", final_dir_);
  }
  fs::remove_all(old, ec);
  committed_ = true;
}

}  // namespace daasim
