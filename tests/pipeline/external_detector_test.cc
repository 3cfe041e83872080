// The external-detector protocol (docs/external_detector.md): a round trip with the shipped
// Python example, and fake detectors that answer garbage, exit, are killed, hang or
// answer for another frame — each a daasim::Error naming what happened, with the process
// reaped and daasim alive (no SIGPIPE death).
#include "daasim/pipeline/external_detector.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "daasim/core/error.h"
#include "daasim/core/process.h"
#include "daasim/pipeline/run.h"
#include "daasim/scenarios/scenario.h"
#include "test_util.h"

namespace daasim::pipeline {
namespace {

using Clock = std::chrono::steady_clock;

// The source tree (the example detector lives there): $DAASIM_SOURCE_DIR for an installed
// test binary, else the tree it was built from.
std::string SourceDir() {
  const char* d = std::getenv("DAASIM_SOURCE_DIR");
  return d && *d ? d : DAASIM_SOURCE_DIR;
}

// Debian's python3 (scripts/setup installs python3-opencv for it), as plots.cc picks it.
std::string Python() {
  return std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
}

std::string Example() { return SourceDir() + "/examples/external_detector/cmo_detector.py"; }

bool HavePythonCv() {
  static const bool have = [] {
    try {
      return RunProcess({Python(), "-c", "import cv2, numpy"}, true).ok();
    } catch (const Error&) {
      return false;
    }
  }();
  return have;
}

// A fake detector: a shell script.
std::vector<std::string> Sh(const std::string& script) { return {"/bin/sh", "-c", script}; }

// The frame a test sends: a dim background with one bright pixel.
Image8 Dot(int width, int height, int row, int col) {
  Image8 im(width, height, 40);
  im.at(row, col) = 220;
  return im;
}

// The error Exchange throws, with how long it took; fails the test when none is thrown.
struct Failure {
  std::string what;
  double seconds = 0;
};
Failure ExchangeFailure(DetectorProcess* p, int index, const Image8& image) {
  const auto t0 = Clock::now();
  try {
    p->Exchange(index, 0.0, image);
  } catch (const Error& e) {
    return {e.what(), std::chrono::duration<double>(Clock::now() - t0).count()};
  }
  ADD_FAILURE() << "no error";
  return {};
}

// After a failure the process is reaped: waitpid finds no child of that id.
void ExpectReaped(long long pid) {
  int status = 0;
  EXPECT_EQ(::waitpid(static_cast<pid_t>(pid), &status, WNOHANG), -1) << "pid " << pid;
  EXPECT_FALSE(ProcessExists(pid));
}

TEST(ParseExternalAnswerTest, ReadsDetectionsAndRejectsEverythingElse) {
  auto d = ParseExternalAnswer("12 2 518 380 0.83 77.5 402.25 0.11\r", 12, 640, 480, "w");
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].x, 518);
  EXPECT_EQ(d[0].y, 380);
  EXPECT_EQ(d[0].score, 0.83);
  EXPECT_EQ(d[1].x, 77.5);
  EXPECT_TRUE(ParseExternalAnswer("3 0", 3, 8, 8, "w").empty());
  EXPECT_TRUE(ParseExternalAnswer("  3\t0  ", 3, 8, 8, "w").empty());
  for (const char* bad : {"", "3", "3 x", "3 -1", "3 1 1 1", "3 1 1 1 nan", "3 1 1 1 1 1",
                          "3 0 extra", "3 1 8 0 1", "3 1 0 -0.6 1", "three 0", "3.0 0"}) {
    EXPECT_THROW(ParseExternalAnswer(bad, 3, 8, 8, "w"), Error) << bad;
  }
  try {
    ParseExternalAnswer("4 0", 3, 8, 8, "w");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("answered for frame 4 when sent frame 3"),
              std::string::npos)
        << e.what();
  }
  // The line is the error's value, cut at 80 characters in the message.
  const std::string longline = "3 1 " + std::string(200, '7');
  try {
    ParseExternalAnswer(longline, 3, 8, 8, "w");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.value(), longline);
    EXPECT_NE(std::string(e.what()).find(longline.substr(0, 80) + "…(204 bytes)"),
              std::string::npos)
        << e.what();
  }
}

// Frame 0 sent to the fake `script` fails with a message holding `expected`, and the
// process is reaped.
Failure FirstFrameFailure(const std::string& script, double timeout_s,
                          const std::string& expected) {
  DetectorProcess p(Sh(script), timeout_s, 0);
  const long long pid = p.pid();
  const Failure f = ExchangeFailure(&p, 0, Dot(16, 8, 2, 3));
  EXPECT_NE(f.what.find(expected), std::string::npos) << f.what;
  ExpectReaped(pid);
  // Later frames fail at once, naming the earlier failure.
  EXPECT_THROW(p.Exchange(1, 0.0, Dot(16, 8, 2, 3)), Error);
  return f;
}

TEST(DetectorProcessTest, GarbageIsAnErrorQuotingTheLine) {
  const Failure f =
      FirstFrameFailure("echo 'hello, detector'; exec sleep 10", 5, "answer for frame 0");
  EXPECT_NE(f.what.find("(got hello, detector)"), std::string::npos) << f.what;
  EXPECT_LT(f.seconds, 2.0);
}

TEST(DetectorProcessTest, GarbageBeforeReadingALargeFrameIsStillAGarbageError) {
  // It never reads: the write of 640x480 bytes stalls until the line arrives.
  DetectorProcess p(Sh("echo 'garbage here'; exec sleep 10"), 5, 0);
  const Failure f = ExchangeFailure(&p, 0, Dot(640, 480, 2, 3));
  EXPECT_NE(f.what.find("(got garbage here)"), std::string::npos) << f.what;
  EXPECT_LT(f.seconds, 2.0);
}

TEST(DetectorProcessTest, AnEarlyExitIsAnErrorNamingTheStatus) {
  FirstFrameFailure("exit 3", 5, "exited with status 3 before answering frame 0");
}

TEST(DetectorProcessTest, ASignalIsAnErrorNamingIt) {
  FirstFrameFailure("kill -9 $$", 5, "killed by signal 9");
}

TEST(DetectorProcessTest, AHangIsATimeoutWithinItsLimit) {
  const Failure f = FirstFrameFailure("exec sleep 30", 0.3, "did not answer frame 0 within 0.3 s");
  EXPECT_GE(f.seconds, 0.3);
  EXPECT_LT(f.seconds, 1.3);
}

TEST(DetectorProcessTest, AnAnswerForAnotherFrameIsAnError) {
  FirstFrameFailure("echo '7 0'; exec sleep 10", 5, "answered for frame 7 when sent frame 0");
}

TEST(DetectorProcessTest, ExitingAfterSomeFramesWithoutReadingALargeFrameDoesNotKillDaasim) {
  // It reads frame 0 only; frame 1 (more than a pipe holds) meets a closed pipe: EPIPE,
  // no SIGPIPE.
  DetectorProcess p(Sh("head -c $((22 + 17 + 640 * 480)) >/dev/null; echo '0 0'; exit 0"), 5, 0);
  const long long pid = p.pid();
  EXPECT_TRUE(p.Exchange(0, 0.0, Dot(640, 480, 2, 3)).empty());
  const Failure f = ExchangeFailure(&p, 1, Dot(640, 480, 2, 3));
  EXPECT_NE(f.what.find("exited with status 0 before answering frame 1"), std::string::npos)
      << f.what;
  ExpectReaped(pid);
}

TEST(DetectorProcessTest, AMissingProgramIsAnError) {
  EXPECT_THROW(DetectorProcess({"/nonexistent/daasim-detector"}, 1, 0), Error);
  EXPECT_THROW(DetectorProcess({}, 1, 0), Error);
}

TEST(DetectorProcessTest, TheHandshakeAndFramesArriveAsDocumented) {
  // The fake writes what it reads to a file and answers each frame with no detection.
  ::daasim::testing::ScratchDir dir("extdet-wire");
  const std::string log = dir / "wire.bin";
  const std::string script = "head -c $((22 + 17 + 32)) > '" + log +
                             "'; echo '0 0'; head -c $((17 + 32)) >> '" + log +
                             "'; echo '1 1 3 2 9.5'; cat >/dev/null";
  {
    DetectorProcess p(Sh(script), 5, 0);
    EXPECT_TRUE(p.Exchange(0, 0.0, Dot(8, 4, 2, 3)).empty());
    const auto d = p.Exchange(1, 0.25, Dot(8, 4, 1, 1));
    ASSERT_EQ(d.size(), 1u);
    EXPECT_EQ(d[0].score, 9.5);
  }
  const std::string wire = ::daasim::testing::ReadFile(log);
  ASSERT_EQ(wire.size(), 22u + 17 + 32 + 17 + 32);
  EXPECT_EQ(wire.substr(0, 41), "daasim-detector 1 8 4\nframe 0 0.000000\n\x28\x28");
  EXPECT_EQ(static_cast<unsigned char>(wire[39 + 2 * 8 + 3]), 220);
  EXPECT_EQ(wire.substr(71, 16), "frame 1 0.250000");
}

TEST(ExternalDetectorTest, ThePythonExampleFindsTheDotAndScoresItsMap) {
  if (!HavePythonCv()) GTEST_SKIP() << "python3 with cv2 and numpy missing (scripts/setup)";
  ExternalDetectorConfig c;
  c.command = {Python(), Example(), "--threshold", "50"};
  c.threshold = 100;
  ExternalDetector d(c);
  Image8 cmo(64, 48, 0);
  const Image8 frame = Dot(64, 48, 20, 30);
  DetectorInput in{cmo};
  in.frame = &frame;
  d.Step(in);
  ASSERT_EQ(d.detections().size(), 1u);
  EXPECT_EQ(d.detections()[0].x, 30);
  EXPECT_EQ(d.detections()[0].y, 20);
  EXPECT_EQ(d.estimate().statistic, 180);  // 220 - 40: the CMO of the dot
  EXPECT_EQ(d.estimate().row, 20);
  EXPECT_EQ(d.estimate().col, 30);
  const ImageF map = d.OutputMap();
  EXPECT_EQ(map.at(20, 30), 180.0f);
  EXPECT_EQ(map.at(20, 31), 0.0f);
  eval::TruthSample truth;
  truth.in_view = true;
  truth.centre = {30, 20};
  const eval::FrameScore s = d.Score(truth, eval::EvalConfig{});
  EXPECT_TRUE(s.tracked);
  EXPECT_TRUE(s.declared);
  EXPECT_FALSE(s.false_alarm);
  // A flat frame: no detection, statistic 0; the dot on an invalid pixel is dropped.
  const Image8 flat(64, 48, 40);
  in.frame = &flat;
  in.index = 1;
  d.Step(in);
  EXPECT_TRUE(d.detections().empty());
  EXPECT_EQ(d.estimate().statistic, 0);
  Image8 valid(64, 48, 255);
  valid.at(20, 30) = 0;
  in.frame = &frame;
  in.valid = &valid;
  in.index = 2;
  d.Step(in);
  EXPECT_EQ(d.detections().size(), 1u);
  EXPECT_EQ(d.estimate().statistic, 0);
  EXPECT_EQ(d.OutputMap().at(20, 30), 0.0f);
}

TEST(ExternalDetectorTest, AConcurrentSetPassesTheErrorToTheCaller) {
  DetectorSetConfig c;
  c.concurrent = true;
  c.external = ExternalDetectorConfig{};
  c.external->command = Sh("exit 5");
  DetectorSet set(c, detector::LikelihoodTable::Default());
  ASSERT_EQ(set.size(), 3);
  EXPECT_EQ(set.at(2).name(), "external");
  const Image8 frame(32, 24, 10);
  DetectorInput in{frame};
  in.frame = &frame;
  try {
    set.Step(in);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("exited with status 5"), std::string::npos) << e.what();
  }
}

TEST(ExternalDetectorTest, ScenarioKeysLoadAndRelativePathsResolveAgainstTheScenario) {
  ::daasim::testing::ScratchDir dir("extdet-keys");
  std::ofstream(dir / "mine.py") << "pass\n";
  const scenarios::ScenarioConfig c = scenarios::LoadScenarioString(
      "detector:\n  algorithms: viterbi+external\n  external:\n"
      "    command: [python3, mine.py, '--x', '5', ./tool]\n    input: cmo\n"
      "    timeout_s: 2.5\n    threshold: 7\n    name: cnn\n",
      "t", dir.str());
  const DetectorSetConfig d = DetectorSetConfigOf(c);
  EXPECT_FALSE(d.hmm);
  EXPECT_TRUE(d.viterbi);
  ASSERT_TRUE(d.external.has_value());
  // The script that exists there is resolved; "--x", "5" and the missing ./tool are not.
  const std::vector<std::string> expected = {"python3", dir / "mine.py", "--x", "5", "./tool"};
  EXPECT_EQ(d.external->command, expected);
  // argv[0] with a '/' is resolved even when missing (it names a program, not a value).
  EXPECT_EQ(ResolveCommand({"bin/det", "x"}, "/s"), (std::vector<std::string>{"/s/bin/det", "x"}));
  EXPECT_EQ(ResolveCommand({"/abs/det"}, "/s"), (std::vector<std::string>{"/abs/det"}));
  EXPECT_EQ(d.external->input, ExternalDetectorConfig::Input::kCmo);
  EXPECT_EQ(d.external->timeout_s, 2.5);
  EXPECT_EQ(d.external->threshold, 7);
  EXPECT_EQ(d.external->name, "cnn");
  // The emitted scenario loads back to the same keys.
  const scenarios::ScenarioConfig back =
      scenarios::LoadScenarioString(scenarios::EmitScenario(c), "t", dir.str());
  EXPECT_EQ(back.detector.external.command, c.detector.external.command);
  EXPECT_EQ(back.detector.algorithms, scenarios::Algorithms::kViterbiExternal);
  // External without a command, or named like a built-in: one clear error.
  EXPECT_THROW(scenarios::LoadScenarioString("detector: {algorithms: all}\n", "t").Validate(),
               Error);
  EXPECT_THROW(scenarios::LoadScenarioString("detector: {algorithms: external, external: "
                                             "{command: [x], name: hmm}}\n",
                                             "t")
                   .Validate(),
               Error);
  EXPECT_THROW(scenarios::LoadScenarioString("detector: {external: {command: x}}\n", "t"), Error);
}

TEST(ExternalDetectorTest, ARunWithAllThreeWritesRowsForEachAndTheExternalSummary) {
  if (!HavePythonCv()) GTEST_SKIP() << "python3 with cv2 and numpy missing (scripts/setup)";
  ::daasim::testing::ScratchDir dir("extdet-run");
  scenarios::ScenarioConfig c = scenarios::DefaultScenario();
  c.max_frames = 6;
  c.output.plots = false;
  c.sim.camera.width = 160;
  c.sim.camera.height = 120;
  c.detector.algorithms = scenarios::Algorithms::kAll;
  c.detector.external.command = {Python(), Example()};
  c.detector.external.threshold = 15;
  RunOptions o;
  o.quiet = true;
  o.out_dir = dir / "out";
  const RunResult r = RunScenario(c, o);
  ASSERT_EQ(r.others.size(), 1u);
  EXPECT_EQ(r.others[0].first, "external");
  EXPECT_EQ(r.others[0].second.summary.frames, 6);
  EXPECT_TRUE(r.hmm.enabled);
  EXPECT_TRUE(r.viterbi.enabled);
  std::istringstream csv(::daasim::testing::ReadFile(dir / "out/detections.csv"));
  std::string line;
  std::getline(csv, line);  // header
  std::map<std::string, int> rows;
  while (std::getline(csv, line)) {
    std::stringstream cells(line);
    std::string frame, t, range, algo;
    std::getline(cells, frame, ',');
    std::getline(cells, t, ',');
    std::getline(cells, range, ',');
    std::getline(cells, algo, ',');
    ++rows[algo];
  }
  EXPECT_EQ(rows["hmm"], 6);
  EXPECT_EQ(rows["viterbi"], 6);
  EXPECT_EQ(rows["external"], 6);
  EXPECT_EQ(rows.size(), 3u);
  const std::string summary = ::daasim::testing::ReadFile(dir / "out/summary.json");
  EXPECT_NE(summary.find("\"external\": {"), std::string::npos);
}

}  // namespace
}  // namespace daasim::pipeline
