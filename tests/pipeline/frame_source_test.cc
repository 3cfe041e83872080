#include "daasim/pipeline/frame_source.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <random>

#include "daasim/core/error.h"
#include "png_test_writer.h"
#include "test_util.h"

namespace daasim::pipeline {
namespace {

using ::testing::HasSubstr;

std::string OpenError(const std::string& path) {
  try {
    OpenFrameSource(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

void WriteGray(const std::string& path, int w, int h, int value) {
  ASSERT_TRUE(cv::imwrite(path, cv::Mat(h, w, CV_8UC1, cv::Scalar(value))));
}

TEST(FrameSourceTest, FolderFramesComeSortedAndGray) {
  testing::ScratchDir dir("frames");
  WriteGray(dir / "f002.png", 16, 12, 20);
  WriteGray(dir / "f001.png", 16, 12, 10);
  cv::Mat colour(12, 16, CV_8UC3, cv::Scalar(30, 30, 30));
  ASSERT_TRUE(cv::imwrite(dir / "f003.tiff", colour));
  auto src = OpenFrameSource(dir.str());
  EXPECT_EQ(src->FrameCount(), 3);
  Image8 f;
  std::vector<int> values;
  while (src->Next(&f)) {
    EXPECT_EQ(f.width(), 16);
    EXPECT_EQ(f.height(), 12);
    values.push_back(f.at(5, 5));
  }
  EXPECT_EQ(values, (std::vector<int>{10, 20, 30}));
}

TEST(FrameSourceTest, SixteenBitFramesScaleToEightBits) {
  testing::ScratchDir dir("frames16");
  ASSERT_TRUE(cv::imwrite(dir / "a.png", cv::Mat(10, 10, CV_16UC1, cv::Scalar(257 * 200))));
  auto src = OpenFrameSource(dir.str());
  Image8 f;
  ASSERT_TRUE(src->Next(&f));
  EXPECT_EQ(f.at(0, 0), 200);
}

TEST(FrameSourceTest, BadFoldersAreRejectedBeforeAnyFrame) {
  testing::ScratchDir dir("bad");
  EXPECT_THAT(OpenError(dir / "missing"), HasSubstr("no such file or folder"));
  EXPECT_THAT(OpenError(dir.str()), HasSubstr("no frames found"));
  WriteGray(dir / "a.png", 16, 16, 1);
  testing::WriteFile(dir / "notes.txt", "hello");
  EXPECT_THAT(OpenError(dir.str()), HasSubstr("notes.txt: not an image frame"));

  testing::ScratchDir tiny("tiny");
  WriteGray(tiny / "a.png", 1, 1, 1);
  EXPECT_THAT(OpenError(tiny.str()), HasSubstr("frame too small"));

  testing::ScratchDir broken("broken");
  testing::WriteFile(broken / "a.png", "this is not a png");
  EXPECT_THAT(OpenError(broken.str()), HasSubstr("a.png: cannot decode image"));
}

TEST(FrameSourceTest, ASymlinkLoopIsAnErrorNamingTheEntryNotAThrowPastUs) {
  testing::ScratchDir dir("loop");
  WriteGray(dir / "a.png", 16, 16, 1);
  std::filesystem::create_symlink(dir / "loop_b.png", dir / "loop_a.png");
  std::filesystem::create_symlink(dir / "loop_a.png", dir / "loop_b.png");
  const std::string error = OpenError(dir.str());
  EXPECT_THAT(error, HasSubstr(".png: cannot read frame"));
  EXPECT_THAT(error, HasSubstr("loop_"));
  // The input itself a loop.
  EXPECT_THAT(OpenError(dir / "loop_a.png"), HasSubstr("cannot open"));
}

TEST(FrameSourceTest, DifferingSizeIsAnErrorNamingTheFrame) {
  testing::ScratchDir dir("sizes");
  WriteGray(dir / "a.png", 16, 16, 1);
  WriteGray(dir / "b.png", 17, 16, 1);
  auto src = OpenFrameSource(dir.str());
  Image8 f;
  ASSERT_TRUE(src->Next(&f));
  try {
    src->Next(&f);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("b.png: frame size differs from the first frame's 16x16"));
  }
}

void WriteBytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  testing::WriteFile(path, std::string(bytes.begin(), bytes.end()));
}

// The fast grey PNG path (core/png_gray.h) gives the pixels cv::imread gives, for
// OpenCV's own files (its filter choice, each compression level) and each filter type.
TEST(FrameSourceTest, GreyPngFramesDecodeAsCvImreadReadsThem) {
  testing::ScratchDir dir("png8");
  std::mt19937 rng(5);
  Image8 src(61, 47);
  for (int k = 0; k < 10; ++k) {
    for (int r = 0; r < src.height(); ++r) {
      for (int c = 0; c < src.width(); ++c) {
        src.at(r, c) = static_cast<uint8_t>(k % 2 ? rng() : r * k + c + rng() % 4);
      }
    }
    const std::string name = dir / ("f" + std::to_string(k) + ".png");
    if (k < 5) {
      const cv::Mat m(src.height(), src.width(), CV_8UC1, src.data());
      ASSERT_TRUE(cv::imwrite(name, m, {cv::IMWRITE_PNG_COMPRESSION, 2 * k}));
    } else {
      WriteBytes(name, testing::GrayPng(src, {k - 5, (k - 4) % 5}, 100));
    }
  }
  auto src_frames = OpenFrameSource(dir.str());
  Image8 f;
  int n = 0;
  while (src_frames->Next(&f)) {
    const cv::Mat want = cv::imread(src_frames->CurrentName(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(want.type(), CV_8UC1);
    ASSERT_TRUE(f.SameSize(want.cols, want.rows));
    EXPECT_EQ(0, std::memcmp(f.data(), want.data, f.size())) << src_frames->CurrentName();
    ++n;
  }
  EXPECT_EQ(n, 10);
}

// Colour, 16-bit and interlaced PNGs are not the fast path's: they load through OpenCV.
TEST(FrameSourceTest, OtherPngFlavoursStillLoad) {
  testing::ScratchDir dir("pngother");
  ASSERT_TRUE(cv::imwrite(dir / "a.png", cv::Mat(12, 16, CV_8UC3, cv::Scalar(50, 50, 50))));
  ASSERT_TRUE(cv::imwrite(dir / "b.png", cv::Mat(12, 16, CV_16UC1, cv::Scalar(257 * 60))));
  WriteBytes(dir / "c.png", testing::InterlacedGrayPng(Image8(16, 12, 70)));
  WriteGray(dir / "d.PNG", 16, 12, 80);
  auto src = OpenFrameSource(dir.str());
  Image8 f;
  std::vector<int> values;
  while (src->Next(&f)) values.push_back(f.at(11, 15));
  EXPECT_EQ(values, (std::vector<int>{50, 60, 70, 80}));
}

TEST(FrameSourceTest, ABrokenGreyPngIsAnErrorNamingTheFrame) {
  testing::ScratchDir dir("pngbad");
  std::vector<uint8_t> png = testing::GrayPng(Image8(16, 16, 3), {1});
  WriteBytes(dir / "a.png", png);
  png[png.size() - 20] ^= 1;  // inside the last IDAT
  WriteBytes(dir / "b.png", png);
  auto src = OpenFrameSource(dir.str());
  Image8 f;
  ASSERT_TRUE(src->Next(&f));
  EXPECT_EQ(f, Image8(16, 16, 3));
  try {
    src->Next(&f);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("b.png: cannot decode image: CRC mismatch in chunk IDAT"));
  }
}

// A grey PNG the fast path calls broken but libpng decodes (a non-empty IEND, found by
// png_fuzz) still loads, as it did through cv::imread alone.
TEST(FrameSourceTest, AGreyPngOnlyLibpngToleratesStillLoads) {
  testing::ScratchDir dir("pnglenient");
  std::vector<testing::PngChunk> chunks =
      testing::GrayChunks(16, 12, testing::Scanlines(Image8(16, 12, 90), {0}));
  chunks.back().data = {1, 2, 3};  // IEND with data
  WriteBytes(dir / "a.png", testing::PngBytes(chunks));
  auto src = OpenFrameSource(dir.str());
  Image8 f;
  ASSERT_TRUE(src->Next(&f));
  EXPECT_EQ(f, Image8(16, 12, 90));
}

// A colour PNG (cv::imread's to decode) claiming 300000 x 300000: imread's size check
// throws cv::Exception, which must come out as the frame's one-line error.
TEST(FrameSourceTest, AFrameBeyondOpenCvsSizeLimitIsAnErrorNamingTheFrame) {
  testing::ScratchDir dir("pnghuge");
  std::vector<testing::PngChunk> chunks = testing::GrayChunks(4, 4, std::vector<uint8_t>(20, 0));
  chunks[0] = testing::Ihdr(300000, 300000, 8, 2);  // RGB
  WriteBytes(dir / "a.png", testing::PngBytes(chunks));
  try {
    Image8 f;
    OpenFrameSource(dir.str())->Next(&f);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("a.png: cannot decode image: OpenCV refused it"));
  }
}

TEST(FrameSourceTest, BadFilesAreRejected) {
  testing::ScratchDir dir("files");
  testing::WriteFile(dir / "empty.mp4", "");
  EXPECT_THAT(OpenError(dir / "empty.mp4"), HasSubstr("file is empty"));
  testing::WriteFile(dir / "junk.mp4", std::string(1000, 'x'));
  EXPECT_THAT(OpenError(dir / "junk.mp4"), HasSubstr("cannot open as a video"));
}

TEST(FrameSourceTest, ReadsVideoWrittenByOpenCv) {
  testing::ScratchDir dir("video");
  const std::string path = dir / "clip.avi";
  cv::VideoWriter w(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('F', 'F', 'V', '1'), 15,
                    cv::Size(32, 24), false);
  ASSERT_TRUE(w.isOpened());
  for (int i = 0; i < 5; ++i) w.write(cv::Mat(24, 32, CV_8UC1, cv::Scalar(40 * i)));
  w.release();
  auto src = OpenFrameSource(path);
  Image8 f;
  int n = 0;
  while (src->Next(&f)) {
    EXPECT_EQ(f.at(3, 3), 40 * n);  // FFV1 is lossless
    ++n;
  }
  EXPECT_EQ(n, 5);
}

}  // namespace
}  // namespace daasim::pipeline
