// libFuzzer target: groundtruth.json through pipeline::ParseGroundTruth (what `daasim score`
// reads), then the codec's promise: an accepted file written back by GroundTruthJson parses
// to the same file again, and its truth samples can be scored.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "daasim/eval/external_score.h"
#include "daasim/pipeline/groundtruth.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace daasim;
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::optional<pipeline::GroundTruth> truth;
  if (!fuzz::LoadsOrRejects([&] { truth = pipeline::ParseGroundTruth(text, "fuzz.json"); }))
    return 0;
  std::string written, again;
  fuzz::MustSucceed("GroundTruthJson", [&] { written = pipeline::GroundTruthJson(*truth); });
  fuzz::MustSucceed("reparsing GroundTruthJson's output", [&] {
    again = pipeline::GroundTruthJson(pipeline::ParseGroundTruth(written, "written.json"));
  });
  if (again != written) fuzz::Finding("GroundTruthJson's output does not parse back to itself");
  fuzz::MustSucceed("scoring no detections", [&] {
    const auto samples = pipeline::TruthSamples(*truth);
    const std::vector<std::vector<eval::Detection>> none(samples.size());
    eval::ScoreDetections(samples, none, truth->metadata.frame_rate_hz, {});
  });
  return 0;
}
