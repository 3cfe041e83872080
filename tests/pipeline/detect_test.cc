// DetectFootage's threading: decoding ahead and one thread per detector change the time,
// never the bytes; a stage that fails (a frame, a detector) fails the run at that frame,
// whichever thread it happened on, and leaves no output.
#include "daasim/pipeline/detect.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "daasim/core/error.h"
#include "test_util.h"

namespace daasim::pipeline {
namespace {

namespace fs = std::filesystem;

struct Mode {
  bool overlap_decode, concurrent;
  std::string Name() const {
    return std::string(overlap_decode ? "ahead" : "inline") + (concurrent ? "_lanes" : "_one");
  }
};
constexpr Mode kModes[] = {{false, false}, {true, false}, {false, true}, {true, true}};

DetectOptions Options(const Mode& mode, const fs::path& out) {
  DetectOptions o;
  o.overlap_decode = mode.overlap_decode;
  o.detectors.concurrent = mode.concurrent;
  o.out_dir = out.string();
  o.quiet = true;
  return o;
}

SyntheticSequenceConfig SmallSequence(int frames) {
  SyntheticSequenceConfig c;
  c.width = 96;
  c.height = 72;
  c.frames = frames;
  c.start = {30.0, 40.0};
  return c;
}

// Fewer frames than the pipeline holds, and more; with stabilisation (its mask and frame
// travel with each frame) and maps (taken from each detector at that frame).
TEST(DetectFootageTest, EveryThreadingModeWritesTheSameBytes) {
  for (const int frames : {1, 3, 11}) {
    testing::ScratchDir dir("detect-modes");
    for (const Mode& mode : kModes) {
      SyntheticSequence seq(SmallSequence(frames));
      DetectOptions o = Options(mode, dir / mode.Name());
      o.stabilization.method = stabilize::Method::kImage;
      o.write_maps = true;
      const DetectResult r = DetectFootage(&seq, &seq, detector::LikelihoodTable::Default(), o);
      ASSERT_EQ(r.frames, frames) << mode.Name();
      ASSERT_EQ(r.algorithms.size(), 2u);
    }
    const fs::path first = dir / kModes[0].Name();
    char last_map[32];
    std::snprintf(last_map, sizeof(last_map), "maps/hmm_%06d.tiff", frames - 1);
    for (const Mode& mode : kModes) {
      for (const std::string& file : std::vector<std::string>{
               "detections.csv", "truth.csv", "motion.csv", "maps/viterbi_000000.tiff", last_map}) {
        ASSERT_TRUE(fs::exists(first / file)) << file;
        EXPECT_EQ(testing::ReadFile(first / file),
                  testing::ReadFile(fs::path(dir / mode.Name()) / file))
            << mode.Name() << " " << file << " (" << frames << " frames)";
      }
    }
  }
}

// The synthetic sequence until frame `bad`, which cannot be decoded.
class FailingSource : public FrameSource {
 public:
  FailingSource(int frames, int bad) : seq_(SmallSequence(frames)), bad_(bad) {}
  bool Next(Image8* frame) override {
    if (next_ == bad_) throw Error("cannot decode frame", std::to_string(next_), "footage");
    ++next_;
    return seq_.Next(frame);
  }
  int FrameCount() const override { return seq_.FrameCount(); }
  std::string CurrentName() const override { return "frame " + std::to_string(next_); }

 private:
  SyntheticSequence seq_;
  int bad_, next_ = 0;
};

TEST(DetectFootageTest, AFrameThatCannotBeDecodedFailsTheRunInEveryMode) {
  for (const int bad : {0, 2, 9}) {
    for (const Mode& mode : kModes) {
      testing::ScratchDir dir("detect-bad-frame");
      FailingSource source(12, bad);
      try {
        DetectFootage(&source, nullptr, detector::LikelihoodTable::Default(),
                      Options(mode, dir / "out"));
        ADD_FAILURE() << mode.Name() << ": no error for frame " << bad;
      } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("cannot decode frame"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find(std::to_string(bad)), std::string::npos) << e.what();
      }
      EXPECT_FALSE(fs::exists(dir / "out")) << mode.Name() << ": output left by a failed run";
    }
  }
}

TEST(DetectFootageTest, ADetectorThatFailsFailsTheRunInEveryMode) {
  for (const Mode& mode : kModes) {
    testing::ScratchDir dir("detect-bad-detector");
    SyntheticSequence seq(SmallSequence(8));
    DetectOptions o = Options(mode, dir / "out");
    o.detectors.external = ExternalDetectorConfig{};
    o.detectors.external->command = {"/bin/sh", "-c", "exit 5"};
    try {
      DetectFootage(&seq, &seq, detector::LikelihoodTable::Default(), o);
      ADD_FAILURE() << mode.Name() << ": no error";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("exited with status 5"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(dir / "out")) << mode.Name();
  }
}

}  // namespace
}  // namespace daasim::pipeline
