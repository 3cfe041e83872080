#pragma once
// Outputs are written into a staging folder beside the destination and moved into
// place only when the run has finished, so an interrupted or failed run never leaves a
// folder that looks complete. A "<dir>.partial-<pid>" whose process no longer runs is
// removed by the next StagedOutputDir for the same folder.
//
// Every committed folder carries kOutputMarker, the list of what daasim wrote there. An
// existing folder is replaced only when it is empty or holds nothing but the files its
// marker lists (an earlier daasim output); anything else is the user's, and the
// constructor refuses before any work starts unless `force` is set.

#include <string>

namespace daasim {

inline constexpr const char* kOutputMarker = ".daasim-output";

class StagedOutputDir {
 public:
  // Throws daasim::Error when final_dir is not a folder, holds files daasim did not
  // write (unless `force`), or the staging folder cannot be made.
  explicit StagedOutputDir(std::string final_dir, bool force = false);
  ~StagedOutputDir();  // removes the staging folder unless Commit() ran
  StagedOutputDir(const StagedOutputDir&) = delete;
  StagedOutputDir& operator=(const StagedOutputDir&) = delete;

  // Path of `relative` inside the staging folder (sub-folders are created).
  std::string Path(const std::string& relative) const;
  const std::string& final_dir() const { return final_dir_; }
  // Writes the marker and replaces final_dir with the staged folder (an old final_dir is
  // removed). Checks final_dir again: if files daasim did not write appeared during the
  // run, it throws and keeps the staged outputs, naming their folder.
  void Commit();

 private:
  std::string final_dir_, staging_dir_;
  bool force_ = false;
  bool committed_ = false;
  bool keep_staging_ = false;
};

}  // namespace daasim
