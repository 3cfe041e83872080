#pragma once
// A user's detector in the loop: a separate program fed each frame over a pipe, answering
// one line of detections per frame (protocol version 1, docs/external_detector.md).

#include <string>
#include <vector>

#include "daasim/core/image.h"
#include "daasim/pipeline/detector_set.h"

namespace daasim::pipeline {

inline constexpr int kExternalProtocolVersion = 1;

// ExternalDetectorConfig is in detector_set.h (DetectorSetConfig holds one).

// One detection as the program reports it: (x, y) in the pixel convention of
// docs/formats.md (pixel (row r, col c) is centred at (c, r)).
struct ExternalDetection {
  double x = 0, y = 0, score = 0;
};

// The child process and its two pipes. Every failure (the program cannot start, exits,
// is killed, times out, answers garbage or for another frame) throws daasim::Error naming
// the program; the process is then killed and reaped, and later calls throw again.
class DetectorProcess {
 public:
  DetectorProcess(std::vector<std::string> command, double timeout_s, double startup_timeout_s);
  ~DetectorProcess();  // closes its stdin, waits briefly for it to exit, else kills it
  DetectorProcess(const DetectorProcess&) = delete;
  DetectorProcess& operator=(const DetectorProcess&) = delete;

  // Sends frame `index` (the handshake first, on the first call) and returns its answer.
  std::vector<ExternalDetection> Exchange(int index, double t_s, const Image8& image);
  long long pid() const { return pid_; }

 private:
  [[noreturn]] void Fail(const std::string& what, const std::string& value);
  // Writes all of `data` before `deadline_s` (steady clock); false if the program closed
  // its stdin.
  bool WriteAll(const char* data, size_t size, double deadline_s);
  // The next line of the program's stdout (without '\n'), read before `deadline_s`.
  std::string ReadLine(double deadline_s, int index);
  [[noreturn]] void FailEnded(int index);
  void Stop(bool kill_now);

  std::vector<std::string> command_;
  double timeout_s_, startup_timeout_s_;
  int pid_ = -1, to_child_ = -1, from_child_ = -1;
  int width_ = -1, height_ = -1;
  bool failed_ = false;
  std::string buffer_;  // stdout bytes read past the last line
};

// Parses one answer line: `<index> <n> [<x> <y> <score>]×n`, blank-separated. Throws
// daasim::Error with the line as its value (what() cuts it at 80 characters) when it is not exactly
// that for frame `index`, or a position lies outside the width × height image.
std::vector<ExternalDetection> ParseExternalAnswer(const std::string& line, int index, int width,
                                                   int height, const std::string& where);

// Detector over a DetectorProcess: the estimate is the frame's highest-scoring detection
// (statistic = its score; none: statistic 0 at pixel (0, 0)); the output map holds each
// detection's score at its pixel and 0 elsewhere. Detections on invalid pixels are dropped.
class ExternalDetector : public Detector {
 public:
  explicit ExternalDetector(const ExternalDetectorConfig& config);
  const std::string& name() const override { return config_.name; }
  double threshold() const override { return config_.threshold; }
  void Step(const DetectorInput& in) override;
  eval::Estimate estimate() const override { return estimate_; }
  eval::FrameScore Score(const eval::TruthSample& truth,
                         const eval::EvalConfig& config) const override;
  ImageF OutputMap() const override { return map_; }
  const std::vector<ExternalDetection>& detections() const { return detections_; }

 private:
  ExternalDetectorConfig config_;
  DetectorProcess process_;
  std::vector<ExternalDetection> detections_;
  eval::Estimate estimate_;
  ImageF map_;
};

}  // namespace daasim::pipeline
