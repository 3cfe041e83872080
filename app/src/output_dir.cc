#include "daasim/app/output_dir.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "daasim/core/error.h"

namespace daasim::app {
namespace fs = std::filesystem;

StagedOutputDir::StagedOutputDir(std::string final_dir) : final_dir_(std::move(final_dir)) {
  DAASIM_REQUIRE(!final_dir_.empty(), "--out", "", "output folder name is empty");
  while (final_dir_.size() > 1 && final_dir_.back() == '/') final_dir_.pop_back();
  std::error_code ec;
  if (fs::exists(final_dir_, ec) && !fs::is_directory(final_dir_, ec)) {
    throw Error("exists and is not a folder", "", final_dir_);
  }
  const fs::path parent = fs::absolute(final_dir_).parent_path();
  fs::create_directories(parent, ec);
  if (ec) throw Error("cannot create folder: " + ec.message(), "", parent.string());
  staging_dir_ = final_dir_ + ".partial-" + std::to_string(::getpid());
  fs::remove_all(staging_dir_, ec);
  fs::create_directories(staging_dir_, ec);
  if (ec) throw Error("cannot create output folder: " + ec.message(), "", staging_dir_);
}

StagedOutputDir::~StagedOutputDir() {
  if (committed_) return;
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
  const std::string old = final_dir_ + ".old-" + std::to_string(::getpid());
  if (fs::exists(final_dir_, ec)) {
    fs::rename(final_dir_, old, ec);
    if (ec) throw Error("cannot replace the old output: " + ec.message(), "", final_dir_);
  }
  fs::rename(staging_dir_, final_dir_, ec);
  if (ec) throw Error("cannot move outputs into place: " + ec.message(), "", final_dir_);
  fs::remove_all(old, ec);
  committed_ = true;
}

void WriteFloatMap(const StagedOutputDir& out, const std::string& name, int frame, const cv::Mat& map) {
  char file[96];
  std::snprintf(file, sizeof(file), "maps/%s_%06d.tiff", name.c_str(), frame);
  cv::Mat f;
  map.convertTo(f, CV_32F);
  const std::string path = out.Path(file);
  if (!cv::imwrite(path, f)) throw Error("cannot write TIFF map", "", path);
}

void WriteFileAtomically(const std::string& path, const std::string& contents) {
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream f(tmp, std::ios::binary);
    if (!f) throw Error("cannot write file", "", tmp);
    f << contents;
    f.flush();
    if (!f) throw Error("write failed (disk full?)", "", tmp);
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw Error("cannot move file into place: " + ec.message(), "", path);
}

}  // namespace daasim::app
