// `daasim detect` end to end: the real binary on synthetic and bad input.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "test_util.h"

namespace daasim {
namespace {

using ::testing::HasSubstr;
using testing::RunCommand;
namespace fs = std::filesystem;

const std::string kExe = DAASIM_EXE;

std::vector<std::vector<std::string>> ReadCsv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(testing::ReadFile(path));
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::istringstream ls(line);
    std::string c;
    while (std::getline(ls, c, ',')) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

TEST(DetectCommandTest, SyntheticRunWritesOneRowPerFrameAndAlgorithm) {
  testing::ScratchDir dir("detect");
  const int frames = 40;
  auto r = RunCommand(kExe + " detect --synthetic --quiet --frames " + std::to_string(frames) +
                      " --out " + dir / "out");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("40 frames of 640x480"));
  auto rows = ReadCsv(dir / "out/detections.csv");
  ASSERT_EQ(rows.size(), 1u + 2 * frames);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"frame", "algorithm", "statistic", "row", "col",
                                               "declared"}));
  for (size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), 6u);
    EXPECT_EQ(std::stoi(rows[i][0]), static_cast<int>((i - 1) / 2));
    EXPECT_EQ(rows[i][1], (i % 2) ? "hmm" : "viterbi");
    const int row = std::stoi(rows[i][3]), col = std::stoi(rows[i][4]);
    EXPECT_TRUE(row >= 0 && row < 480 && col >= 0 && col < 640);
    EXPECT_TRUE(rows[i][5] == "0" || rows[i][5] == "1");
  }
  EXPECT_TRUE(fs::exists(dir / "out/truth.csv"));
}

TEST(DetectCommandTest, MapsAreFloatTiffsPerFrame) {
  testing::ScratchDir dir("maps");
  auto r = RunCommand(kExe + " detect --synthetic --quiet --frames 3 --algo viterbi --maps --out " +
                      dir / "out");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  cv::Mat m = cv::imread(dir / "out/maps/viterbi_000002.tiff", cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(m.empty());
  EXPECT_EQ(m.type(), CV_32FC1);
  EXPECT_EQ(m.cols, 640);
  EXPECT_TRUE(fs::exists(dir / "out/maps/cmo_000000.tiff"));
  EXPECT_FALSE(fs::exists(dir / "out/maps/hmm_000000.tiff"));
}

// Decoding ahead and the two filters side by side change the time, never the result;
// and the HMM's map is the one its statistic is read from (maps/hmm, as `daasim run`).
TEST(DetectCommandTest, OverlappedAndSerialRunsWriteTheSameBytes) {
  testing::ScratchDir dir("overlap");
  fs::create_directories(dir / "frames");
  for (int i = 0; i < 12; ++i) {
    cv::Mat m(96, 128, CV_8UC1, cv::Scalar(90));
    m.at<uint8_t>(40 + i / 3, 20 + i) = 170;
    m.at<uint8_t>(70, 100) = static_cast<uint8_t>(60 + 7 * i);
    char name[32];
    std::snprintf(name, sizeof(name), "frames/%03d.png", i);
    cv::imwrite(dir / name, m);
  }
  for (const char* mode : {"", " --serial"}) {
    auto r = RunCommand(kExe + " detect " + dir / "frames" + " --quiet --maps --out " +
                        dir / (std::string("out") + (*mode ? "_serial" : "")) + mode);
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  EXPECT_EQ(testing::ReadFile(dir / "out/detections.csv"),
            testing::ReadFile(dir / "out_serial/detections.csv"));
  for (const char* map : {"hmm_000011.tiff", "viterbi_000011.tiff", "cmo_000005.tiff"}) {
    EXPECT_EQ(testing::ReadFile(dir / (std::string("out/maps/") + map)),
              testing::ReadFile(dir / (std::string("out_serial/maps/") + map)))
        << map;
  }
  EXPECT_EQ(ReadCsv(dir / "out/detections.csv").size(), 1u + 2 * 12);
}

TEST(DetectCommandTest, FolderInputRuns) {
  testing::ScratchDir dir("folder");
  fs::create_directories(dir / "frames");
  for (int i = 0; i < 4; ++i) {
    cv::Mat m(48, 64, CV_8UC1, cv::Scalar(100));
    m.at<uint8_t>(20, 10 + i) = 160;
    cv::imwrite(dir / ("frames/" + std::to_string(i) + ".png"), m);
  }
  auto r = RunCommand(kExe + " detect " + dir / "frames" + " --quiet --out " + dir / "out");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(ReadCsv(dir / "out/detections.csv").size(), 1u + 2 * 4);
}

// OpenCV's image and video codecs are a module loaded on first use (media/codecs.h): 8-bit
// grey PNG frames, which core's decoder reads, never load it; JPEG frames do. Nor does
// detect, which never renders, load libOSMesa (render/src/gl_api.h). LD_DEBUG=libs makes
// the dynamic loader name every library it looks for.
TEST(DetectCommandTest, GreyPngFramesNeverLoadTheImageAndVideoCodecs) {
  testing::ScratchDir dir("codecs");
  fs::create_directories(dir / "png");
  fs::create_directories(dir / "jpg");
  for (int i = 0; i < 3; ++i) {
    const cv::Mat m(48, 64, CV_8UC1, cv::Scalar(90 + i));
    cv::imwrite(dir / ("png/" + std::to_string(i) + ".png"), m);
    cv::imwrite(dir / ("jpg/" + std::to_string(i) + ".jpg"), m);
  }
  for (const std::string kind : {"png", "jpg"}) {
    auto r = RunCommand("LD_DEBUG=libs " + kExe + " detect " + dir / kind + " --quiet --out " +
                        dir / ("out_" + kind));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const bool loaded = r.output.find("libdaasim_media_codecs") != std::string::npos;
    EXPECT_EQ(loaded, kind == "jpg") << kind;
    EXPECT_EQ(r.output.find("libopencv_imgcodecs") != std::string::npos, kind == "jpg") << kind;
    EXPECT_EQ(r.output.find("libopencv_videoio") != std::string::npos, kind == "jpg") << kind;
    EXPECT_EQ(r.output.find("libOSMesa"), std::string::npos) << kind;
    EXPECT_EQ(r.output.find("libLLVM"), std::string::npos) << kind;
    EXPECT_EQ(ReadCsv(dir / ("out_" + kind + "/detections.csv")).size(), 1u + 2 * 3);
  }
}

// A codecs module that cannot be loaded is one line naming it, exit 2, and no output.
TEST(DetectCommandTest, AMissingCodecsModuleIsOneLineAndExitTwo) {
  testing::ScratchDir dir("nomodule");
  fs::create_directories(dir / "jpg");
  cv::imwrite(dir / "jpg/0.jpg", cv::Mat(48, 64, CV_8UC1, cv::Scalar(90)));
  auto r = RunCommand("DAASIM_MEDIA_MODULE=" + dir / "absent.so" + " " + kExe + " detect " +
                      dir / "jpg" + " --quiet --out " + dir / "out");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_NE(r.output.find(dir / "absent.so"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("DAASIM_MEDIA_MODULE"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// Footage whose camera shakes by known shifts: `--stabilize image` recovers the shifts
// (motion.csv) and the detectors still find the target, reported in the input frames'
// pixels (where the target is drawn), not in the stabilised frames'.
TEST(DetectCommandTest, StabilizedFootageReportsMotionAndInputFramePixels) {
  testing::ScratchDir dir("stab");
  fs::create_directories(dir / "frames");
  const int w = 480, h = 360, n = 30;  // room for tiles inside the search margin
  // Fields: 16 px blocks of random grey, edges softened (texture at the scale the image
  // method looks for, like the rendered terrain).
  cv::Mat blocks((h + 64) / 16, (w + 64) / 16, CV_8UC1), texture;
  cv::RNG rng(5);
  rng.fill(blocks, cv::RNG::UNIFORM, 40, 160);
  cv::resize(blocks, texture, cv::Size(w + 64, h + 64), 0, 0, cv::INTER_NEAREST);
  cv::GaussianBlur(texture, texture, cv::Size(0, 0), 1.5);
  std::vector<cv::Point2d> offset(n), target(n);
  double ox = 0, oy = 0;
  for (int i = 0; i < n; ++i) {
    if (i > 0) {
      ox = std::clamp(ox + rng.uniform(-5.0, 5.0), -20.0, 20.0);
      oy = std::clamp(oy + rng.uniform(-5.0, 5.0), -20.0, 20.0);
    }
    offset[i] = {ox, oy};
    // The frame shows the texture moved by the offset (camera shake), sub-pixel.
    cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, ox - 32, 0, 1, oy - 32);
    cv::Mat frame;
    cv::warpAffine(texture, frame, shift, cv::Size(w, h), cv::INTER_LINEAR);
    // A small bright target, still in the world: it shakes with the background.
    target[i] = {240 + ox, 180 + oy};
    cv::circle(frame,
               cv::Point(static_cast<int>(std::lround(target[i].x)),
                         static_cast<int>(std::lround(target[i].y))),
               1, cv::Scalar(250), cv::FILLED);
    char name[32];
    std::snprintf(name, sizeof(name), "frames/%03d.png", i);
    cv::imwrite(dir / name, frame);
  }
  auto r = RunCommand(kExe + " detect " + dir / "frames" + " --stabilize image --quiet --out " +
                      dir / "out");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("motion.csv"));
  const auto motion = ReadCsv(dir / "out/motion.csv");
  ASSERT_EQ(motion.size(), 1u + n);
  EXPECT_EQ(motion[0][0], "frame");
  int valid = 0;
  std::string reasons;
  for (int i = 1; i < n; ++i) {
    const auto& row = motion[static_cast<size_t>(i) + 1];
    if (row[1] != "1") {
      reasons += std::to_string(i) + ": " + (row.size() > 8 ? row[8] : "") + "\n";
      continue;
    }
    ++valid;
    EXPECT_NEAR(std::stod(row[2]), offset[i].x - offset[i - 1].x, 0.25) << i;
    EXPECT_NEAR(std::stod(row[3]), offset[i].y - offset[i - 1].y, 0.25) << i;
  }
  EXPECT_GE(valid, n - 3) << reasons;
  // Over the last 10 frames both detectors are on the target in the input frames.
  const auto det = ReadCsv(dir / "out/detections.csv");
  int near = 0, rows = 0;
  for (size_t i = 1; i < det.size(); ++i) {
    const int k = std::stoi(det[i][0]);
    if (k < n - 10) continue;
    ++rows;
    const double du = std::stoi(det[i][4]) - target[k].x, dv = std::stoi(det[i][3]) - target[k].y;
    near += std::hypot(du, dv) <= 2.5;
  }
  EXPECT_EQ(rows, 20);
  EXPECT_GE(near, 18) << "estimates in the input frames' pixels";
}

struct BadCase {
  std::string name, args, message;
};
// ctest lists the case by its flags, not by the struct's bytes.
void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name << ": " << c.args; }

class DetectBadInputTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(DetectBadInputTest, ExitsTwoWithOneLineAndNoOutput) {
  testing::ScratchDir dir("bad");
  fs::create_directories(dir / "empty");
  fs::create_directories(dir / "mixed");
  cv::imwrite(dir / "mixed/a.png", cv::Mat(16, 16, CV_8UC1, cv::Scalar(1)));
  testing::WriteFile(dir / "mixed/readme.txt", "x");
  fs::create_directories(dir / "tiny");
  cv::imwrite(dir / "tiny/a.png", cv::Mat(1, 1, CV_8UC1, cv::Scalar(1)));
  fs::create_directories(dir / "sizes");
  cv::imwrite(dir / "sizes/a.png", cv::Mat(16, 16, CV_8UC1, cv::Scalar(1)));
  cv::imwrite(dir / "sizes/b.png", cv::Mat(20, 16, CV_8UC1, cv::Scalar(1)));
  testing::WriteFile(dir / "empty.mp4", "");
  testing::WriteFile(dir / "bad_table.csv", "cmo_value,ratio\n0,1\n");
  testing::WriteFile(dir / "junk.mp4", std::string(4000, 'x'));

  std::string args = GetParam().args;
  for (std::string key : {"DIR"}) {
    for (size_t p; (p = args.find(key)) != std::string::npos;)
      args.replace(p, key.size(), dir.str());
  }
  auto r = RunCommand(kExe + " detect " + args + " --quiet --out " + dir / "out");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr(GetParam().message));
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out")) << "no output folder on bad input";
  for (const auto& e : fs::directory_iterator(dir.str())) {
    EXPECT_EQ(e.path().filename().string().find("out.partial"), std::string::npos);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, DetectBadInputTest,
    ::testing::Values(
        BadCase{"Missing", "DIR/nope.mp4", "nope.mp4: no such file or folder"},
        BadCase{"EmptyFile", "DIR/empty.mp4", "empty.mp4: file is empty"},
        BadCase{"JunkVideo", "DIR/junk.mp4", "junk.mp4: cannot open as a video"},
        BadCase{"EmptyFolder", "DIR/empty", "no frames found"},
        BadCase{"NonImage", "DIR/mixed", "readme.txt: not an image frame"},
        BadCase{"TinyFrames", "DIR/tiny", "frame too small"},
        BadCase{"DifferingSizes", "DIR/sizes", "frame size differs"},
        BadCase{"DifferingSizesStabilized", "DIR/sizes --stabilize image", "frame size differs"},
        BadCase{"UnknownStabilizeMethod", "--synthetic --stabilize kalman", "--stabilize"},
        BadCase{"GyroOnFootage", "--synthetic --stabilize gyro", "without a gyro"},
        BadCase{"UnknownFlag", "--synthetic --mapz", "unknown flag (did you mean '--maps'?)"},
        BadCase{"UnknownAlgo", "--synthetic --algo kalman",
                "--algo: expected hmm, viterbi or both"},
        BadCase{"NegativeThreshold", "--synthetic --threshold-hmm -1",
                "--threshold-hmm: expected a value in"},
        BadCase{"NoInput", "", "missing INPUT"},
        BadCase{"MissingTable", "--synthetic --likelihood DIR/none.csv", "none.csv"},
        BadCase{"ShortTable", "--synthetic --likelihood DIR/bad_table.csv", "bad_table.csv"}),
    [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace daasim
