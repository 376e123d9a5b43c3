#include "semslam/io/image_io.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include <signal.h>
#include <sys/resource.h>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "semslam/core/file_util.h"
#include "semslam/core/status.h"
#include "test_paths.h"
#include "test_util.h"

namespace semslam::io {
namespace {
namespace fs = std::filesystem;
using semslam::testing::CountFiles;
using semslam::testing::ScratchDir;
using semslam::testing::WriteText;

template <typename T>
Image<T> RandomImage(int w, int h, int c, unsigned seed, int max_value) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(0, max_value);
  Image<T> img(w, h, c);
  for (auto& v : img.buffer()) v = static_cast<T>(u(rng));
  return img;
}

TEST(ImageIo, ColorRoundTripIsRgb) {
  const fs::path dir = ScratchDir();
  ColorImage rgb = RandomImage<uint8_t>(17, 9, 3, 1, 255);
  rgb.at(0, 0, 0) = 200;  // R
  rgb.at(0, 0, 1) = 100;  // G
  rgb.at(0, 0, 2) = 10;   // B
  ASSERT_TRUE(WriteColorImage(dir / "c.png", rgb).ok());
  auto back = ReadColorImage(dir / "c.png");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_TRUE(*back == rgb);
  // Independently: OpenCV reads BGR, so the file holds (B, G, R) = (10, 100, 200).
  const cv::Mat bgr = cv::imread((dir / "c.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(bgr.empty());
  EXPECT_EQ(bgr.at<cv::Vec3b>(0, 0), cv::Vec3b(10, 100, 200));
  // Grey from colour uses the luma weights (within rounding).
  auto gray = ReadGrayImage(dir / "c.png");
  ASSERT_TRUE(gray.ok());
  EXPECT_NEAR(gray->at(0, 0), 0.299 * 200 + 0.587 * 100 + 0.114 * 10, 1.0);
}

TEST(ImageIo, GrayAndGreyAsColor) {
  const fs::path dir = ScratchDir();
  const GrayImage g = RandomImage<uint8_t>(8, 5, 1, 2, 255);
  ASSERT_TRUE(WriteGrayImage(dir / "g.png", g).ok());
  auto back = ReadGrayImage(dir / "g.png");
  ASSERT_TRUE(back.ok());
  EXPECT_TRUE(*back == g);
  auto as_rgb = ReadColorImage(dir / "g.png");
  ASSERT_TRUE(as_rgb.ok());
  ASSERT_EQ(as_rgb->channels(), 3);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(as_rgb->at(3, 2, c), g.at(3, 2));
}

TEST(ImageIo, DepthAndLabelPngRoundTrip16Bit) {
  const fs::path dir = ScratchDir();
  const RawDepthImage raw = RandomImage<uint16_t>(31, 7, 1, 3, 65535);
  ASSERT_TRUE(WriteRawDepthPng(dir / "d.png", raw).ok());
  auto back = ReadRawDepthPng(dir / "d.png");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_TRUE(*back == raw);

  const LabelImage labels = RandomImage<uint16_t>(13, 11, 1, 4, 40000);
  ASSERT_TRUE(WriteLabelPng(dir / "l.png", labels).ok());
  auto lb = ReadLabelPng(dir / "l.png");
  ASSERT_TRUE(lb.ok());
  EXPECT_TRUE(*lb == labels);

  // Metres with scale 5000: k / 5000 m survives exactly as raw k; 0 and 65535 are invalid.
  RawDepthImage r2(4, 1);
  r2.at(0, 0) = 0;
  r2.at(1, 0) = 1;
  r2.at(2, 0) = 12345;
  r2.at(3, 0) = 65535;
  ASSERT_TRUE(WriteRawDepthPng(dir / "d2.png", r2).ok());
  auto m = ReadDepthPng(dir / "d2.png", 5000.0);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->at(0, 0), 0.0f);
  EXPECT_FLOAT_EQ(m->at(1, 0), 1.0f / 5000.0f);
  EXPECT_FLOAT_EQ(m->at(2, 0), 12345.0f / 5000.0f);
  EXPECT_EQ(m->at(3, 0), 0.0f);
  ASSERT_TRUE(WriteDepthPng(dir / "d3.png", *m, 5000.0).ok());
  auto r3 = ReadRawDepthPng(dir / "d3.png");
  ASSERT_TRUE(r3.ok());
  EXPECT_EQ(r3->at(1, 0), 1);
  EXPECT_EQ(r3->at(2, 0), 12345);
  EXPECT_EQ(r3->at(3, 0), 0);
  EXPECT_FALSE(ReadDepthPng(dir / "d2.png", 0.0).ok());

  // An 8-bit file is not a depth image.
  ASSERT_TRUE(WriteGrayImage(dir / "g.png", GrayImage(3, 3, 1, 7)).ok());
  EXPECT_ERROR_AT(ReadRawDepthPng(dir / "g.png").status(), "g.png", 0);
  // ... but 8-bit labels are widened.
  auto l8 = ReadLabelPng(dir / "g.png");
  ASSERT_TRUE(l8.ok());
  EXPECT_EQ(l8->at(1, 1), 7);
}

TEST(ImageIo, PfmRoundTripIsBitExact) {
  const fs::path dir = ScratchDir();
  Image<float> img(6, 4, 1);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 6; ++x) img.at(x, y) = static_cast<float>(x * 0.1 - y * 1e-7 + y * 1000);
  img.at(5, 3) = std::numeric_limits<float>::quiet_NaN();
  ASSERT_TRUE(WriteFloatPfm(dir / "f.pfm", img).ok());
  auto back = ReadFloatPfm(dir / "f.pfm");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->width(), 6);
  ASSERT_EQ(back->height(), 4);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 6; ++x) {
      if (x == 5 && y == 3) {
        EXPECT_TRUE(std::isnan(back->at(x, y)));
      } else {
        EXPECT_EQ(back->at(x, y), img.at(x, y));
      }
    }
  // Rows are stored bottom-up: the first data row is the image's last row.
  const std::string bytes = *ReadFileToString(dir / "f.pfm");
  const std::string header = "Pf\n6 4\n-1\n";
  ASSERT_EQ(bytes.substr(0, header.size()), header);
  float first;
  std::memcpy(&first, bytes.data() + header.size(), 4);
  EXPECT_EQ(first, img.at(0, 3));
  // Three channels.
  Image<float> c3(2, 2, 3, 0.5f);
  c3.at(1, 0, 2) = -3.25f;
  ASSERT_TRUE(WriteFloatPfm(dir / "c.pfm", c3).ok());
  auto b3 = ReadFloatPfm(dir / "c.pfm");
  ASSERT_TRUE(b3.ok());
  EXPECT_TRUE(*b3 == c3);
  // Truncated.
  WriteText(dir / "t.pfm", bytes.substr(0, bytes.size() - 3));
  EXPECT_ERROR_AT(ReadFloatPfm(dir / "t.pfm").status(), "t.pfm", 0);
}

TEST(ImageIo, ErrorsNameTheFile) {
  const fs::path dir = ScratchDir();
  EXPECT_EQ(ReadColorImage(dir / "none.png").status().code(), StatusCode::kNotFound);
  EXPECT_ERROR_AT(ReadColorImage(dir / "none.png").status(), "none.png", 0);
  WriteText(dir / "junk.png", "this is not a png");
  EXPECT_ERROR_AT(ReadColorImage(dir / "junk.png").status(), "junk.png", 0);
  EXPECT_ERROR_AT(ReadLabelPng(dir / "junk.png").status(), "junk.png", 0);
}

TEST(ImageIo, FailedWriteLeavesNoFile) {
  const fs::path dir = ScratchDir();
  const ColorImage rgb(4, 4, 3, 9);
  EXPECT_FALSE(WriteColorImage(dir / "c.unknown_ext", rgb).ok());
  EXPECT_FALSE(WriteRawDepthPng(dir / "d.jpg", RawDepthImage(4, 4, 1, 3)).ok());
  EXPECT_FALSE(WriteColorImage(dir / "e.png", ColorImage()).ok());
  EXPECT_FALSE(WriteColorImage(dir / "g.png", GrayImage(3, 3, 1)).ok());  // wrong channel count
  EXPECT_EQ(CountFiles(dir), 0u);
  ASSERT_TRUE(WriteColorImage(dir / "sub" / "ok.jpg", rgb).ok());  // creates the folder
  EXPECT_EQ(CountFiles(dir / "sub"), 1u);
}

std::string Bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A smooth image (JPEG-friendly) with some texture so the file has a few kB of scan data.
ColorImage TexturedImage(int w, int h) {
  ColorImage img(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) img.at(x, y, c) = static_cast<uint8_t>((x * (c + 1) + y * 3 + (x * y) % 17) % 256);
  return img;
}

// What `status` says, with the file named and nothing printed by libpng / libjpeg.
#define EXPECT_REJECTED(expr, code_, file, what)                                          \
  do {                                                                                    \
    ::testing::internal::CaptureStderr();                                                 \
    const ::semslam::Status st_ = (expr).status();                                        \
    const std::string err_ = ::testing::internal::GetCapturedStderr();                    \
    EXPECT_EQ(st_.code(), code_) << st_.ToString();                                       \
    EXPECT_NE(st_.message().find(std::string(file)), std::string::npos) << st_.message(); \
    EXPECT_NE(st_.message().find(what), std::string::npos) << st_.message();              \
    EXPECT_EQ(err_, "") << "a decoder printed its own line";                              \
  } while (0)

TEST(ImageVerify, TruncatedAndCorruptPngAreParseErrorsBeforeDecoding) {
  const fs::path dir = ScratchDir();
  ASSERT_TRUE(WriteRawDepthPng(dir / "d.png", RandomImage<uint16_t>(40, 30, 1, 5, 65535)).ok());
  const std::string png = Bytes(dir / "d.png");
  WriteText(dir / "half.png", png.substr(0, png.size() / 2));
  EXPECT_REJECTED(ReadRawDepthPng(dir / "half.png"), StatusCode::kParseError, "half.png", "truncated PNG");
  EXPECT_REJECTED(ReadLabelPng(dir / "half.png"), StatusCode::kParseError, "half.png", "truncated PNG");
  EXPECT_REJECTED(ReadColorImage(dir / "half.png"), StatusCode::kParseError, "half.png", "truncated PNG");
  EXPECT_REJECTED(ReadGrayImage(dir / "half.png"), StatusCode::kParseError, "half.png", "truncated PNG");
  EXPECT_REJECTED(InspectImageFile(dir / "half.png"), StatusCode::kParseError, "half.png", "truncated PNG");
  // Without its IEND chunk (the last 12 bytes).
  WriteText(dir / "noend.png", png.substr(0, png.size() - 12));
  EXPECT_REJECTED(ReadRawDepthPng(dir / "noend.png"), StatusCode::kParseError, "noend.png", "without an IEND chunk");
  // One flipped bit in the image data: the chunk's CRC no longer matches.
  std::string flipped = png;
  flipped[flipped.size() / 2] ^= 0x10;
  WriteText(dir / "flip.png", flipped);
  EXPECT_REJECTED(ReadRawDepthPng(dir / "flip.png"), StatusCode::kParseError, "flip.png", "CRC mismatch");
  // Every strict prefix holding the signature is rejected (and none crashes); shorter ones are
  // no PNG at all (left to the decoders, which find none).
  for (size_t n = 8; n < png.size(); ++n)
    EXPECT_FALSE(InspectImageBytes(std::string_view(png).substr(0, n), "p.png").ok()) << n;
  // A header declaring far more pixels than the data can hold (a decompression bomb).
  std::string bomb = png;
  bomb[16] = 0x40;  // IHDR width: 40 -> 0x40000028 pixels
  const uint32_t crc = [&] {
    uint32_t c = 0xFFFFFFFFu;
    for (size_t i = 12; i < 12 + 17; ++i) {
      c ^= static_cast<unsigned char>(bomb[i]);
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    }
    return c ^ 0xFFFFFFFFu;
  }();
  for (int b = 0; b < 4; ++b) bomb[29 + b] = static_cast<char>((crc >> (24 - 8 * b)) & 0xFF);
  WriteText(dir / "bomb.png", bomb);
  EXPECT_REJECTED(ReadRawDepthPng(dir / "bomb.png"), StatusCode::kParseError, "bomb.png", "more than its");
}

TEST(ImageVerify, TruncatedJpegIsAParseErrorWithoutLibjpegWarnings) {
  const fs::path dir = ScratchDir();
  ASSERT_TRUE(WriteColorImage(dir / "c.jpg", TexturedImage(160, 120)).ok());
  const std::string jpg = Bytes(dir / "c.jpg");
  ASSERT_GT(jpg.size(), 3000u);
  WriteText(dir / "cut.jpg", jpg.substr(0, jpg.size() * 2 / 3));
  EXPECT_REJECTED(ReadColorImage(dir / "cut.jpg"), StatusCode::kParseError, "cut.jpg", "truncated JPEG");
  EXPECT_REJECTED(ReadGrayImage(dir / "cut.jpg"), StatusCode::kParseError, "cut.jpg", "truncated JPEG");
  // Only the EOI marker missing.
  WriteText(dir / "noeoi.jpg", jpg.substr(0, jpg.size() - 2));
  EXPECT_REJECTED(ReadColorImage(dir / "noeoi.jpg"), StatusCode::kParseError, "noeoi.jpg", "without an EOI marker");
  // Every prefix that stops before the EOI marker is rejected.
  for (size_t n = 0; n + 1 < jpg.size(); n += 7)
    EXPECT_FALSE(InspectImageBytes(std::string_view(jpg).substr(0, n), "c.jpg").ok()) << n;
  // Bytes after EOI (padding some writers add) are ignored, as libjpeg ignores them.
  WriteText(dir / "padded.jpg", jpg + std::string(64, '\0'));
  auto padded = ReadColorImage(dir / "padded.jpg");
  ASSERT_TRUE(padded.ok()) << padded.status().ToString();
  auto plain = ReadColorImage(dir / "c.jpg");
  ASSERT_TRUE(plain.ok());
  EXPECT_TRUE(*padded == *plain);
  auto info = InspectImageFile(dir / "c.jpg");
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->format, "jpeg");
  EXPECT_EQ(info->width, 160);
  EXPECT_EQ(info->height, 120);
  EXPECT_EQ(info->channels, 3);
  EXPECT_EQ(info->bit_depth, 8);
}

TEST(ImageVerify, TextAndEmptyFilesNameTheFile) {
  const fs::path dir = ScratchDir();
  WriteText(dir / "text.png", "this is not a png\n");
  WriteText(dir / "empty.jpg", "");
  EXPECT_REJECTED(ReadColorImage(dir / "text.png"), StatusCode::kParseError, "text.png", "not an image file");
  EXPECT_REJECTED(InspectImageFile(dir / "text.png"), StatusCode::kParseError, "text.png", "not an image file");
  EXPECT_REJECTED(ReadColorImage(dir / "empty.jpg"), StatusCode::kParseError, "empty.jpg", "empty file");
  EXPECT_REJECTED(ReadRawDepthPng(dir / "text.png", 4, 3), StatusCode::kParseError, "text.png", "not an image file");
  EXPECT_REJECTED(ReadLabelPng(dir / "text.png"), StatusCode::kParseError, "text.png", "not an image file");
}

TEST(ImageVerify, DepthOfTheWrongTypeOrSizeSaysWhatWasExpected) {
  const fs::path dir = ScratchDir();
  ASSERT_TRUE(WriteGrayImage(dir / "g8.png", GrayImage(8, 6, 1, 7)).ok());
  ASSERT_TRUE(WriteColorImage(dir / "c.png", ColorImage(8, 6, 3, 7)).ok());
  ASSERT_TRUE(WriteColorImage(dir / "c.jpg", ColorImage(8, 6, 3, 7)).ok());
  ASSERT_TRUE(WriteRawDepthPng(dir / "small.png", RawDepthImage(4, 3, 1, 1000)).ok());
  EXPECT_REJECTED(ReadRawDepthPng(dir / "g8.png", 8, 6), StatusCode::kInvalidArgument, "g8.png",
                  "g8.png: 8-bit image, expected 16-bit depth (CV_16U) of 8x6");
  EXPECT_REJECTED(ReadRawDepthPng(dir / "c.png", 8, 6), StatusCode::kInvalidArgument, "c.png",
                  "8-bit 3-channel image, expected 16-bit depth (CV_16U) of 8x6");
  EXPECT_REJECTED(ReadRawDepthPng(dir / "c.jpg"), StatusCode::kInvalidArgument, "c.jpg", "JPEG image");
  EXPECT_REJECTED(ReadRawDepthPng(dir / "small.png", 8, 6), StatusCode::kInvalidArgument, "small.png",
                  "small.png: image is 4x3, expected 16-bit depth (CV_16U) of 8x6");
  EXPECT_TRUE(ReadRawDepthPng(dir / "small.png", 4, 3).ok());
  EXPECT_TRUE(ReadRawDepthPng(dir / "small.png").ok());  // no size expected
  auto info = InspectImageFile(dir / "small.png");
  ASSERT_TRUE(info.ok());
  EXPECT_TRUE(CheckDepthFormat(dir / "small.png", *info, 4, 3).ok());
  EXPECT_EQ(CheckDepthFormat(dir / "small.png", *info, 5, 3).code(), StatusCode::kInvalidArgument);
}

// PFM depth (float metres, as mvs_depth writes it): the header is inspected like a PNG's, and
// ReadDepthPfm checks channels and size and makes non-finite and non-positive values invalid.
TEST(ImageVerify, PfmDepthHeaderIsInspectedAndItsInvalidValuesAreZero) {
  const fs::path dir = ScratchDir();
  DepthImage d(4, 3, 1, 61.5f);
  d.at(0, 0) = std::nanf("");
  d.at(1, 0) = -1.0f;
  d.at(2, 0) = std::numeric_limits<float>::infinity();
  ASSERT_TRUE(WriteFloatPfm(dir / "d.pfm", d).ok());
  ASSERT_TRUE(WriteFloatPfm(dir / "n.pfm", Image<float>(4, 3, 3, 0.5f)).ok());
  auto info = InspectImageFile(dir / "d.pfm");
  ASSERT_TRUE(info.ok()) << info.status().ToString();
  EXPECT_EQ(info->format, "pfm");
  EXPECT_EQ(info->width, 4);
  EXPECT_EQ(info->height, 3);
  EXPECT_EQ(info->channels, 1);
  EXPECT_TRUE(CheckDepthFormat(dir / "d.pfm", *info, 4, 3).ok());
  EXPECT_EQ(CheckDepthFormat(dir / "d.pfm", *info, 5, 3).code(), StatusCode::kInvalidArgument);
  auto depth = ReadDepthPfm(dir / "d.pfm", 4, 3);
  ASSERT_TRUE(depth.ok()) << depth.status().ToString();
  EXPECT_EQ(depth->at(0, 0), 0.0f);
  EXPECT_EQ(depth->at(1, 0), 0.0f);
  EXPECT_EQ(depth->at(2, 0), 0.0f);
  EXPECT_EQ(depth->at(3, 0), 61.5f);
  EXPECT_EQ(depth->at(3, 2), 61.5f);
  EXPECT_REJECTED(ReadDepthPfm(dir / "n.pfm"), StatusCode::kInvalidArgument, "n.pfm",
                  "3-channel PFM, expected single-channel depth in metres");
  EXPECT_REJECTED(ReadDepthPfm(dir / "d.pfm", 8, 6), StatusCode::kInvalidArgument, "d.pfm",
                  "image is 4x3, expected single-channel PFM depth of 8x6");
  // A truncated PFM is a parse error at inspection, before any decoding.
  auto bytes_or = ReadFileToString(dir / "d.pfm");
  ASSERT_TRUE(bytes_or.ok());
  const std::string& bytes = *bytes_or;
  EXPECT_FALSE(InspectImageBytes(std::string_view(bytes).substr(0, bytes.size() - 1), "t.pfm").ok());
}

TEST(ImageVerify, ValidFilesDecodeAndEncodeExactlyAsOpenCvDoes) {
  const fs::path dir = ScratchDir();
  const ColorImage rgb = TexturedImage(64, 48);
  const RawDepthImage raw = RandomImage<uint16_t>(33, 21, 1, 6, 65535);
  const GrayImage gray = RandomImage<uint8_t>(19, 7, 1, 7, 255);
  ASSERT_TRUE(WriteColorImage(dir / "c.png", rgb).ok());
  ASSERT_TRUE(WriteColorImage(dir / "c.jpg", rgb).ok());
  ASSERT_TRUE(WriteRawDepthPng(dir / "d.png", raw).ok());
  ASSERT_TRUE(WriteGrayImage(dir / "g.png", gray).ok());
  // The files hold the bytes cv::imwrite writes.
  cv::Mat bgr(rgb.height(), rgb.width(), CV_8UC3);
  for (int y = 0; y < rgb.height(); ++y)
    for (int x = 0; x < rgb.width(); ++x)
      bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(rgb.at(x, y, 2), rgb.at(x, y, 1), rgb.at(x, y, 0));
  const cv::Mat d16(raw.height(), raw.width(), CV_16UC1, const_cast<uint16_t*>(raw.data()));
  const cv::Mat g8(gray.height(), gray.width(), CV_8UC1, const_cast<uint8_t*>(gray.data()));
  ASSERT_TRUE(cv::imwrite((dir / "ref_c.png").string(), bgr));
  ASSERT_TRUE(cv::imwrite((dir / "ref_c.jpg").string(), bgr));
  ASSERT_TRUE(cv::imwrite((dir / "ref_d.png").string(), d16));
  ASSERT_TRUE(cv::imwrite((dir / "ref_g.png").string(), g8));
  for (const char* n : {"c.png", "c.jpg", "d.png", "g.png"})
    EXPECT_EQ(Bytes(dir / n), Bytes(dir / (std::string("ref_") + n))) << n;
  // Decoding gives what cv::imread gives.
  auto jc = ReadColorImage(dir / "c.jpg");
  ASSERT_TRUE(jc.ok());
  const cv::Mat ref = cv::imread((dir / "c.jpg").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(ref.type(), CV_8UC3);
  for (int y = 0; y < ref.rows; ++y)
    for (int x = 0; x < ref.cols; ++x)
      for (int c = 0; c < 3; ++c) ASSERT_EQ(jc->at(x, y, c), ref.at<cv::Vec3b>(y, x)[2 - c]) << x << "," << y;
  auto jd = ReadRawDepthPng(dir / "d.png");
  ASSERT_TRUE(jd.ok());
  EXPECT_TRUE(*jd == raw);
  auto info = InspectImageFile(dir / "d.png");
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->format, "png");
  EXPECT_EQ(info->width, 33);
  EXPECT_EQ(info->height, 21);
  EXPECT_EQ(info->channels, 1);
  EXPECT_EQ(info->bit_depth, 16);
}

// A write that the OS refuses (here: past the file size limit, EFBIG with SIGXFSZ ignored) is an
// I/O error naming the file, and leaves neither the file nor a temporary behind.
TEST(ImageVerify, FailedWriteIsAnIoErrorAndLeavesNoPartialFile) {
  const fs::path dir = ScratchDir();
  rlimit old{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
  auto* old_handler = signal(SIGXFSZ, SIG_IGN);
  rlimit small = old;
  small.rlim_cur = 2000;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  const Status png = WriteRawDepthPng(dir / "big.png", RandomImage<uint16_t>(200, 100, 1, 8, 65535));
  const Status jpg = WriteColorImage(dir / "big.jpg", TexturedImage(320, 240));
  setrlimit(RLIMIT_FSIZE, &old);
  signal(SIGXFSZ, old_handler);
  EXPECT_EQ(png.code(), StatusCode::kIoError) << png.ToString();
  EXPECT_NE(png.message().find("big.png"), std::string::npos) << png.message();
  EXPECT_EQ(jpg.code(), StatusCode::kIoError) << jpg.ToString();
  EXPECT_NE(jpg.message().find("big.jpg"), std::string::npos) << jpg.message();
  EXPECT_EQ(CountFiles(dir), 0u);
  // An extension without an encoder is bad usage, not an I/O error.
  EXPECT_EQ(WriteColorImage(dir / "c.unknown_ext", ColorImage(4, 4, 3, 1)).code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace semslam::io
