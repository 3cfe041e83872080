#include "daasim/pipeline/frame_source.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "daasim/core/error.h"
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
