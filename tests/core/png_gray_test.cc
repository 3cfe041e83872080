#include "daasim/core/png_gray.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <random>

#include "daasim/core/error.h"
#include "png_test_writer.h"

namespace daasim {
namespace {

using testing::GrayChunks;
using testing::GrayPng;
using ::testing::HasSubstr;
using testing::PngBytes;
using testing::PngChunk;

Image8 RandomImage(int w, int h, uint32_t seed) {
  std::mt19937 rng(seed);
  Image8 im(w, h);
  for (size_t i = 0; i < im.size(); ++i) im.data()[i] = static_cast<uint8_t>(rng());
  return im;
}

// Smooth with noise: the filters' predictions matter, as in rendered frames.
Image8 SmoothImage(int w, int h, uint32_t seed) {
  std::mt19937 rng(seed);
  Image8 im(w, h);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) im.at(r, c) = static_cast<uint8_t>(r + 2 * c + rng() % 3);
  }
  return im;
}

Image8 Decoded(const std::vector<uint8_t>& png) {
  PngGrayDecoder d;
  Image8 out;
  EXPECT_TRUE(d.Decode(png.data(), png.size(), "t.png", &out));
  return out;
}

std::string DecodeError(const std::vector<uint8_t>& png) {
  PngGrayDecoder d;
  Image8 out;
  try {
    d.Decode(png.data(), png.size(), "bad.png", &out);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(PngGrayTest, EachFilterTypeAndAMixDecodeToTheSource) {
  const std::vector<std::vector<int>> filter_sets = {{0}, {1}, {2}, {3}, {4}, {4, 0, 3, 1, 2}};
  for (const auto& filters : filter_sets) {
    for (const Image8& src : {RandomImage(37, 23, 1), SmoothImage(64, 9, 2)}) {
      EXPECT_EQ(Decoded(GrayPng(src, filters)), src) << "filters[0] " << filters[0];
    }
  }
}

TEST(PngGrayTest, ThinAndOddSizes) {
  // Widths at and around the 16-byte blocks of the Sub filter's prefix sum too.
  const int sizes[][2] = {{1, 1},    {1, 17}, {17, 1}, {3, 5},  {255, 2}, {2, 255},
                          {1001, 3}, {15, 4}, {16, 4}, {32, 3}, {33, 2}};
  for (const auto& s : sizes) {
    for (int f = 0; f <= 4; ++f) {
      const Image8 src = RandomImage(s[0], s[1], 10 * f + s[0]);
      EXPECT_EQ(Decoded(GrayPng(src, {f, (f + 2) % 5})), src) << s[0] << "x" << s[1];
    }
  }
}

TEST(PngGrayTest, ImagesWrittenByOpenCvDecodeAsCvImreadReadsThem) {
  for (int level : {0, 1, 3, 9}) {
    for (const Image8& src : {RandomImage(50, 31, 3), SmoothImage(200, 120, 4)}) {
      const cv::Mat m(src.height(), src.width(), CV_8UC1, const_cast<uint8_t*>(src.data()));
      std::vector<uint8_t> png;
      ASSERT_TRUE(cv::imencode(".png", m, png, {cv::IMWRITE_PNG_COMPRESSION, level}));
      const cv::Mat back = cv::imdecode(png, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
      ASSERT_EQ(back.type(), CV_8UC1);
      const Image8 ours = Decoded(png);
      ASSERT_TRUE(ours.SameSize(back.cols, back.rows));
      EXPECT_EQ(0, std::memcmp(ours.data(), back.data, ours.size())) << "level " << level;
      EXPECT_EQ(ours, src);
    }
  }
}

TEST(PngGrayTest, ManyIdatChunksAndAncillaryChunks) {
  const Image8 src = SmoothImage(40, 30, 5);
  const std::vector<uint8_t> raw = testing::Scanlines(src, {0, 1, 2, 3, 4});
  for (size_t idat : {1, 7, 100, 100000})
    EXPECT_EQ(Decoded(PngBytes(GrayChunks(40, 30, raw, idat))), src);
  std::vector<PngChunk> chunks = GrayChunks(40, 30, raw, 50);
  chunks.insert(chunks.begin() + 1, {"tEXt", {'a', 0, 'b'}});
  chunks.insert(chunks.begin() + 2, {"IDAT", {}});       // an empty IDAT is legal
  chunks.insert(chunks.end() - 1, {"zzZz", {1, 2, 3}});  // unknown ancillary after the IDATs
  EXPECT_EQ(Decoded(PngBytes(chunks)), src);
}

TEST(PngGrayTest, TheImageBufferIsKeptWhenTheSizeMatches) {
  PngGrayDecoder d;
  Image8 out;
  const std::vector<uint8_t> a = GrayPng(RandomImage(30, 20, 6), {1});
  const std::vector<uint8_t> b = GrayPng(RandomImage(30, 20, 7), {2});
  ASSERT_TRUE(d.Decode(a.data(), a.size(), "a.png", &out));
  const uint8_t* pixels = out.data();
  ASSERT_TRUE(d.Decode(b.data(), b.size(), "b.png", &out));
  EXPECT_EQ(out.data(), pixels);
  EXPECT_EQ(out, RandomImage(30, 20, 7));
}

TEST(PngGrayTest, EveryTruncationIsAnError) {
  const std::vector<uint8_t> png = GrayPng(SmoothImage(9, 7, 8), {1, 4}, 20);
  for (size_t n = 8; n < png.size(); ++n) {
    const std::vector<uint8_t> cut(png.begin(), png.begin() + n);
    EXPECT_THAT(DecodeError(cut), HasSubstr("bad.png: cannot decode image: ")) << n;
  }
  EXPECT_THAT(DecodeError({png.begin(), png.begin() + 40}), HasSubstr("truncated"));
}

TEST(PngGrayTest, BrokenFilesAreErrorsThatSayWhat) {
  const Image8 src = RandomImage(12, 10, 9);
  const std::vector<uint8_t> raw = testing::Scanlines(src, {1});
  const auto with = [&](auto edit) {
    std::vector<PngChunk> c = GrayChunks(12, 10, raw, 64);
    edit(&c);
    return DecodeError(PngBytes(c));
  };
  EXPECT_THAT(with([](auto* c) { (*c)[0].bad_crc = true; }),
              HasSubstr("CRC mismatch in chunk IHDR"));
  EXPECT_THAT(with([](auto* c) { (*c)[2].bad_crc = true; }),
              HasSubstr("CRC mismatch in chunk IDAT"));
  EXPECT_THAT(with([](auto* c) { c->pop_back(); }), HasSubstr("no IEND"));
  EXPECT_THAT(with([](auto* c) { std::swap((*c)[0], (*c)[1]); }),
              HasSubstr("first chunk is not IHDR"));
  EXPECT_THAT(with([](auto* c) {
                c->insert(c->begin() + 2, {"tIME", {1}});
              }),
              HasSubstr("IDAT chunks are not consecutive"));
  EXPECT_THAT(with([](auto* c) {
                c->insert(c->begin() + 1, {"ZZZZ", {}});
              }),
              HasSubstr("unknown critical chunk (got ZZZZ)"));
  EXPECT_THAT(with([](auto* c) { c->insert(c->begin() + 1, c->front()); }),
              HasSubstr("second IHDR"));
  EXPECT_THAT(with([](auto* c) { c->back().data = {0}; }), HasSubstr("IEND chunk is not empty"));
  EXPECT_THAT(with([](auto* c) { c->erase(c->begin() + 1, c->end() - 1); }), HasSubstr("no IDAT"));
  // A stream libdeflate cannot inflate is libpng's to refuse (or, for a bad Adler-32 only,
  // to decode with a warning): not handled here.
  EXPECT_EQ(with([](auto* c) { (*c)[1].data[5] ^= 0xff; }), "no error");
  EXPECT_THAT(with([](auto* c) { (*c)[0] = testing::Ihdr(0, 10); }), HasSubstr("1..2^31-1"));
  EXPECT_THAT(with([](auto* c) { (*c)[0] = testing::Ihdr(20000, 20000); }), HasSubstr("too large"));
  EXPECT_THAT(with([](auto* c) { (*c)[0] = testing::Ihdr(3000, 3000); }), HasSubstr("too short"));
  EXPECT_THAT(with([](auto* c) { (*c)[0].data[10] = 1; }), HasSubstr("compression method"));
  EXPECT_THAT(with([](auto* c) { (*c)[0].data[11] = 1; }), HasSubstr("filter method"));

  // The zlib stream inflates to fewer or more bytes than 10 rows of 1 + 12.
  EXPECT_THAT(with([](auto* c) { (*c)[0] = testing::Ihdr(12, 11); }), HasSubstr("ends early"));

  std::vector<uint8_t> bad_filter = raw;
  bad_filter[13 * 4] = 5;  // row 4
  EXPECT_THAT(DecodeError(PngBytes(GrayChunks(12, 10, bad_filter))),
              HasSubstr("bad filter type in row 4 (got 5)"));

  // One error line, however hostile the chunk type.
  const std::string e = with([](auto* c) { c->insert(c->begin() + 1, {"A\nBC", {}}); });
  EXPECT_THAT(e, HasSubstr("invalid chunk type"));
  EXPECT_EQ(e.find('\n'), std::string::npos);
}

TEST(PngGrayTest, OtherFlavoursAreNotHandledAndLeaveTheImageAlone) {
  const cv::Mat grey16(8, 8, CV_16UC1, cv::Scalar(1000));
  const cv::Mat bgr(8, 8, CV_8UC3, cv::Scalar(1, 2, 3));
  const cv::Mat bgra(8, 8, CV_8UC4, cv::Scalar(1, 2, 3, 4));
  std::vector<std::vector<uint8_t>> files(3);
  ASSERT_TRUE(cv::imencode(".png", grey16, files[0]));
  ASSERT_TRUE(cv::imencode(".png", bgr, files[1]));
  ASSERT_TRUE(cv::imencode(".png", bgra, files[2]));
  files.push_back(testing::InterlacedGrayPng(RandomImage(13, 11, 10)));
  files.push_back(PngBytes({testing::Ihdr(8, 8, 4, 0), {"IEND", {}}}));  // 4-bit grey
  files.push_back(PngBytes({testing::Ihdr(8, 8, 8, 4), {"IEND", {}}}));  // grey + alpha
  files.push_back(PngBytes({testing::Ihdr(8, 8, 8, 3), {"IEND", {}}}));  // palette
  std::vector<PngChunk> plte = GrayChunks(4, 4, std::vector<uint8_t>(20, 0));
  plte.insert(plte.begin() + 1, {"PLTE", {0, 0, 0}});
  files.push_back(PngBytes(plte));
  const std::string jpeg_ish = "\xff\xd8\xff\xe0 not a png";
  files.emplace_back(jpeg_ish.begin(), jpeg_ish.end());
  files.emplace_back();
  PngGrayDecoder d;
  for (size_t i = 0; i < files.size(); ++i) {
    Image8 out(3, 2, 7);
    EXPECT_FALSE(d.Decode(files[i].data(), files[i].size(), "x.png", &out)) << i;
    EXPECT_EQ(out, Image8(3, 2, 7)) << i;
  }
  // The interlaced writer is right: OpenCV reads its file as the source image.
  const std::vector<uint8_t>& interlaced = files[3];
  const cv::Mat back = cv::imdecode(interlaced, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  ASSERT_EQ(back.type(), CV_8UC1);
  const Image8 src = RandomImage(13, 11, 10);
  EXPECT_EQ(0, std::memcmp(back.data, src.data(), src.size()));
}

// What libpng only warns about is not an error here: the fallback (cv::imread) decides,
// as it did before this decoder, and it decodes these.
TEST(PngGrayTest, FaultsLibpngOnlyWarnsAboutAreLeftToTheFallback) {
  const Image8 src = RandomImage(12, 10, 4);
  const std::vector<uint8_t> raw = testing::Scanlines(src, {2});
  std::vector<std::vector<uint8_t>> files;  // each decoded by libpng, with a warning
  std::vector<PngChunk> text = GrayChunks(12, 10, raw);
  text.insert(text.begin() + 1, {"tEXt", {'k', 0, 'v'}});
  text[1].bad_crc = true;  // an ancillary chunk's CRC
  files.push_back(PngBytes(text));
  std::vector<PngChunk> more = GrayChunks(12, 10, raw);
  more[0] = testing::Ihdr(12, 9);  // ten rows of data for nine
  files.push_back(PngBytes(more));
  // The zlib stream's Adler-32 wrong, in an IDAT of its own after the rows' data (found by
  // png_fuzz): libpng has every row by then and only warns. (In the rows' own chunk it
  // would be an error for libpng too; either way it is libpng's call.)
  std::vector<PngChunk> adler = GrayChunks(12, 10, raw);
  ASSERT_EQ(adler.size(), 3u);
  std::vector<uint8_t> stream = adler[1].data;
  adler[1].data.assign(stream.begin(), stream.end() - 4);
  adler.insert(adler.begin() + 2, {"IDAT", {stream.end() - 4, stream.end()}});
  adler[2].data.back() ^= 1;
  files.push_back(PngBytes(adler));
  PngGrayDecoder d;
  for (size_t i = 0; i < files.size(); ++i) {
    Image8 out(3, 2, 7);
    EXPECT_FALSE(d.Decode(files[i].data(), files[i].size(), "x.png", &out)) << i;
    EXPECT_EQ(out, Image8(3, 2, 7)) << i;
    const cv::Mat m = cv::imdecode(files[i], cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
    ASSERT_FALSE(m.empty()) << i;
    ASSERT_EQ(m.type(), CV_8UC1) << i;
    ASSERT_EQ(m.cols, src.width()) << i;
    ASSERT_GE(m.rows, 9) << i;  // the too-much-data file declares nine rows
    EXPECT_EQ(0, std::memcmp(m.data, src.data(), static_cast<size_t>(m.total()))) << i;
  }
  // A side above libpng's 1 000 000: its refusal, not ours.
  const std::vector<uint8_t> wide =
      PngBytes(GrayChunks(1000001, 1, std::vector<uint8_t>(1000002, 0)));
  Image8 out;
  EXPECT_FALSE(d.Decode(wide.data(), wide.size(), "x.png", &out));
}

TEST(PngGrayTest, DecodeFileReadsTheFileAndAMissingOneIsNotHandled) {
  const std::string path = ::testing::TempDir() + "/daasim_png_gray_test.png";
  const Image8 src = SmoothImage(33, 21, 11);
  const std::vector<uint8_t> png = GrayPng(src, {3});
  std::FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  ASSERT_EQ(std::fwrite(png.data(), 1, png.size(), f), png.size());
  std::fclose(f);
  PngGrayDecoder d;
  Image8 out;
  ASSERT_TRUE(d.DecodeFile(path, &out));
  EXPECT_EQ(out, src);
  std::remove(path.c_str());
  EXPECT_FALSE(d.DecodeFile(path, &out));
  // A directory, and a file that is not a PNG, are not read as one.
  EXPECT_FALSE(d.DecodeFile(::testing::TempDir(), &out));
  f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  std::fputs("GIF89a, not a png at all", f);
  std::fclose(f);
  EXPECT_FALSE(d.DecodeFile(path, &out));
  std::remove(path.c_str());
  EXPECT_EQ(out, src) << "untouched by the calls that returned false";
}

}  // namespace
}  // namespace daasim
