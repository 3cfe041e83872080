#include "daasim/media/codecs.h"

#include <gtest/gtest.h>
#include <link.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

namespace daasim::media {
namespace {

// Whether a shared library whose file name contains `name` is mapped into this process.
bool LibraryLoaded(const char* name) {
  struct Query {
    const char* name;
    bool found;
  } q{name, false};
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void* data) {
        auto* query = static_cast<Query*>(data);
        if (info->dlpi_name != nullptr && std::strstr(info->dlpi_name, query->name) != nullptr) {
          query->found = true;
        }
        return 0;
      },
      &q);
  return q.found;
}

std::filesystem::path Scratch(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("daasim-codecs-test-" + std::to_string(::getpid()) + "-" + name);
}

// This binary links daasim_media only: OpenCV's codecs come in with the first call, not
// with the process. ctest runs each test in a process of its own, and in a run of the whole
// binary this test comes first (file order), so nothing has touched the codecs before it.
TEST(CodecsTest, ModuleAndOpenCvCodecsLoadOnFirstUse) {
  ASSERT_FALSE(CodecsLoaded());
  EXPECT_FALSE(LibraryLoaded("libopencv_imgcodecs"));
  EXPECT_FALSE(LibraryLoaded("libopencv_videoio"));
  std::vector<uint8_t> png;
  ASSERT_TRUE(EncodePng(cv::Mat(4, 6, CV_8UC1, cv::Scalar(7)), &png));
  EXPECT_TRUE(CodecsLoaded());
  EXPECT_TRUE(LibraryLoaded("libdaasim_media_codecs"));
  EXPECT_TRUE(LibraryLoaded("libopencv_imgcodecs"));
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(std::memcmp(png.data(), "\x89PNG", 4), 0);
}

TEST(CodecsTest, ImagesRoundTripThroughFilesAtTheirDepth) {
  cv::Mat grey(5, 7, CV_8UC1), deep(3, 4, CV_16UC1);
  cv::randu(grey, 0, 256);
  cv::randu(deep, 0, 65536);
  const auto a = Scratch("grey.png"), b = Scratch("deep.png");
  ASSERT_TRUE(WriteImage(a.string(), grey));
  ASSERT_TRUE(WriteImage(b.string(), deep));
  const cv::Mat grey_back = ReadImage(a.string()), deep_back = ReadImage(b.string());
  ASSERT_EQ(grey_back.type(), CV_8UC1);
  ASSERT_EQ(deep_back.type(), CV_16UC1);
  EXPECT_EQ(cv::norm(grey_back, grey, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(deep_back, deep, cv::NORM_INF), 0);
  std::filesystem::remove(a);
  std::filesystem::remove(b);
}

TEST(CodecsTest, WhatCannotBeReadOrWrittenIsEmptyOrFalseNotAnError) {
  const auto junk = Scratch("junk.png");
  { std::ofstream(junk) << "not an image"; }
  EXPECT_TRUE(ReadImage(junk.string()).empty());
  EXPECT_TRUE(ReadImage(Scratch("missing.png").string()).empty());
  const auto junk_video = Scratch("junk.mp4");
  { std::ofstream(junk_video) << "not a video"; }
  EXPECT_EQ(OpenVideo(junk_video.string()), nullptr);
  const cv::Mat m(4, 4, CV_8UC1, cv::Scalar(1));
  EXPECT_FALSE(WriteImage((Scratch("no-such-dir") / "x.png").string(), m));
  EXPECT_EQ(CreateVideo((Scratch("no-such-dir") / "x.mp4").string(), "mp4v", 10, 16, 16), nullptr);
  EXPECT_EQ(CreateVideo(Scratch("x.mp4").string(), "mp4", 10, 16, 16), nullptr)
      << "a codec name that is not four characters";
  std::filesystem::remove(junk);
  std::filesystem::remove(junk_video);
}

// A video written through the module reads back with its frame count and size.
TEST(CodecsTest, VideoRoundTripsFrameCountAndSize) {
  const auto path = Scratch("clip.mp4");
  {
    auto writer = CreateVideo(path.string(), "mp4v", 15, 64, 48);
    ASSERT_NE(writer, nullptr);
    for (int k = 0; k < 5; ++k) writer->Write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(40 * k)));
  }
  auto reader = OpenVideo(path.string());
  ASSERT_NE(reader, nullptr);
  cv::Mat frame;
  int frames = 0;
  while (reader->Read(&frame)) {
    EXPECT_EQ(frame.cols, 64);
    EXPECT_EQ(frame.rows, 48);
    ++frames;
  }
  EXPECT_EQ(frames, 5);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace daasim::media
