#pragma once
// The files of one `daasim run` (truth.csv, objects.csv with traffic or birds, detections.csv,
// video.mp4, frames/*.png, maps/*.tiff, summary.json, plots), written into a staged folder that is
// moved into place only by Commit().

#include <fstream>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "daasim/core/image.h"
#include "daasim/core/output_dir.h"
#include "daasim/media/codecs.h"
#include "daasim/pipeline/detector_set.h"
#include "daasim/pipeline/run.h"
#include "daasim/scenarios/scenario.h"
#include "daasim/sim/camera.h"
#include "daasim/sim/truth.h"

namespace daasim::pipeline {

class RunOutputs {
 public:
  // Opens the staging folder and every stream the scenario's output settings ask for.
  // force: replace out_dir even if it holds files daasim did not write.
  RunOutputs(const scenarios::ScenarioConfig& config, const std::string& out_dir, bool force,
             const sim::CameraIntrinsics& intrinsics);

  // One frame: its truth row, one detections row per detector, and the optional video
  // frame, PNG and maps.
  void WriteFrame(const FrameRecord& record, const Image8& image, const Image8& cmo,
                  const DetectorSet& detectors);
  // The closed loop's tracks.csv rows of one frame (AlertingChain::AppendTracksCsvRows).
  void WriteTracks(const std::string& rows) { tracks_file_ << rows; }
  // daa_trajectories.csv: both runs of the closed loop, one row per sample.
  void WriteDaaTrajectories(const DaaResult& daa);
  // Closes the streams, writes summary.json and the plots, moves the folder into place;
  // returns the final folder.
  std::string Commit(const nlohmann::ordered_json& summary);

 private:
  const scenarios::ScenarioConfig& config_;
  scenarios::OutputSettings settings_;
  StagedOutputDir dir_;
  std::ofstream truth_file_, detections_file_, tracks_file_;
  std::ofstream objects_file_;  // open when the scene has more objects than the intruder
  std::string objects_rows_;
  sim::TruthCsvWriter truth_writer_;
  std::unique_ptr<media::VideoWriter> video_;
  cv::Mat overlay_;
};

}  // namespace daasim::pipeline
