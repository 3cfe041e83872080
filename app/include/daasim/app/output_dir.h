#pragma once
// Outputs are written into a staging folder beside the destination and moved into
// place only when the run has finished, so an interrupted or failed run never leaves a
// folder that looks complete. (A leftover "<dir>.partial-<pid>" is safe to delete.)

#include <string>

namespace cv {
class Mat;
}

namespace daasim::app {

class StagedOutputDir {
 public:
  explicit StagedOutputDir(std::string final_dir);
  ~StagedOutputDir();  // removes the staging folder unless Commit() ran
  StagedOutputDir(const StagedOutputDir&) = delete;
  StagedOutputDir& operator=(const StagedOutputDir&) = delete;

  // Path of `relative` inside the staging folder (sub-folders are created).
  std::string Path(const std::string& relative) const;
  const std::string& final_dir() const { return final_dir_; }
  // Replaces final_dir with the staged folder (an old final_dir is removed).
  void Commit();

 private:
  std::string final_dir_, staging_dir_;
  bool committed_ = false;
};

// Writes `map` as a 32-bit float TIFF at maps/<name>_<frame, 6 digits>.tiff in `out`.
void WriteFloatMap(const StagedOutputDir& out, const std::string& name, int frame, const cv::Mat& map);

// Writes `contents` to `path` through a temporary file and rename.
void WriteFileAtomically(const std::string& path, const std::string& contents);

}  // namespace daasim::app
