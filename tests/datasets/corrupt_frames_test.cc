// Corrupt, truncated and mistyped frame files and bad ground-truth poses on tiny generated
// datasets: every one is an error naming the file, in the one frame-loading path every tool shares
// (FrameSource::Read), in `dataset info`'s checks (VerifyFrameFiles, SummarizeDataset), and at
// load for poses. No real data needed.
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fixture.h"
#include "semslam/datasets/dataset_ops.h"
#include "semslam/datasets/frame_source.h"
#include "test_paths.h"

namespace semslam {
namespace {

namespace fs = std::filesystem;
using datasets::OpenDataset;
using datasets::OpenOptions;
using datasets::ReadOptions;
using datasets::Severity;
using testing::ReadText;
using testing::TumFixture;
using testing::WriteText;


bool Contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// The error diagnostic with `code` whose message names `file`, or null.
const datasets::Diagnostic* FindError(const std::vector<datasets::Diagnostic>& ds, const std::string& code,
                                      const std::string& file) {
  for (const auto& d : ds)
    if (d.severity == Severity::kError && d.code == code && Contains(d.message, file)) return &d;
  return nullptr;
}

std::string Join(const std::vector<datasets::Diagnostic>& ds) {
  std::string s;
  for (const auto& d : ds) s += std::string(SeverityName(d.severity)) + " " + d.code + ": " + d.message + "\n";
  return s;
}

// Writes `n` bytes of the file back (cut short).
void Truncate(const fs::path& p, size_t n) { WriteText(p, ReadText(p).substr(0, n)); }

enum class DepthDamage { kText, kTruncated, kEightBit, kWrongSize };

struct DamageCase {
  DepthDamage damage;
  StatusCode code;
  std::string diagnostic;
  std::string says;  // part of the message
};

class CorruptDepth : public ::testing::TestWithParam<DamageCase> {};

void Damage(const fs::path& p, DepthDamage d) {
  switch (d) {
    case DepthDamage::kText:
      WriteText(p, "not a depth image\n");
      break;
    case DepthDamage::kTruncated:
      Truncate(p, ReadText(p).size() / 2);
      break;
    case DepthDamage::kEightBit:
      ASSERT_TRUE(cv::imwrite(p.string(), cv::Mat(24, 32, CV_8UC1, cv::Scalar(9))));
      break;
    case DepthDamage::kWrongSize:
      ASSERT_TRUE(cv::imwrite(p.string(), cv::Mat(12, 16, CV_16UC1, cv::Scalar(5000))));
      break;
  }
}

// One depth image of a TUM copy damaged (frame 1: not the frame sampled at open): reading that
// frame fails naming the file in every tool's path, other frames read, and `dataset info`'s
// checks report it.
TEST_P(CorruptDepth, IsAnErrorNamingTheFileWhereverDepthIsRead) {
  TumFixture fx;
  fx.n = 5;
  fx.dir = testing::ScratchDir() / "seq";
  fx.Write();
  const std::string name = testing::Sec(fx.depth_t[1]) + ".png";
  const fs::path bad = fx.dir / "depth" / name;
  Damage(bad, GetParam().damage);
  auto src = OpenDataset(fx.dir);
  ASSERT_TRUE(src.ok()) << src.status().message();
  ::testing::internal::CaptureStderr();
  auto f = (*src)->Read(1);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "") << "a decoder printed its own line";
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().code(), GetParam().code) << f.status().message();
  EXPECT_TRUE(Contains(f.status().message(), "depth/" + name)) << f.status().message();
  EXPECT_TRUE(Contains(f.status().message(), GetParam().says)) << f.status().message();
  ReadOptions no_depth;
  no_depth.depth = false;
  EXPECT_TRUE((*src)->Read(1, no_depth).ok());
  EXPECT_TRUE((*src)->Read(0).ok());
  // dataset info: the file check finds it without decoding; the summary carries the error.
  const auto found = (*src)->VerifyFrameFiles();
  EXPECT_NE(FindError(found, GetParam().diagnostic, name), nullptr) << Join(found);
  auto summary = datasets::SummarizeDataset(**src);
  ASSERT_TRUE(summary.ok());
  EXPECT_TRUE(summary->has_errors());
  EXPECT_NE(FindError(summary->diagnostics, GetParam().diagnostic, name), nullptr) << Join(summary->diagnostics);
  // dataset convert fails naming the file and leaves no output.
  datasets::ConvertOptions co;
  co.input = fx.dir;
  co.output = fx.dir.parent_path() / "converted";
  auto conv = datasets::ConvertDataset(co);
  ASSERT_FALSE(conv.ok());
  EXPECT_TRUE(Contains(conv.status().message(), name)) << conv.status().message();
  EXPECT_FALSE(fs::exists(co.output));
}

std::string DamageName(const ::testing::TestParamInfo<DamageCase>& info) {
  static const char* const kNames[] = {"Text", "Truncated", "EightBit", "WrongSize"};
  return kNames[static_cast<int>(info.param.damage)];
}

INSTANTIATE_TEST_SUITE_P(
    Damages, CorruptDepth,
    ::testing::Values(DamageCase{DepthDamage::kText, StatusCode::kParseError, "unreadable_file", "not an image file"},
                      DamageCase{DepthDamage::kTruncated, StatusCode::kParseError, "unreadable_file", "truncated PNG"},
                      DamageCase{DepthDamage::kEightBit, StatusCode::kInvalidArgument, "depth_format",
                                 ".png: 8-bit image, expected 16-bit depth (CV_16U) of 32x24"},
                      DamageCase{DepthDamage::kWrongSize, StatusCode::kInvalidArgument, "depth_format",
                                 ".png: image is 16x12, expected 16-bit depth (CV_16U) of 32x24"}),
    DamageName);

// OpenOptions::skip_bad_frames: the damaged frames (here the middle one, which a plain open samples
// and fails on, and the last) are left out, the rest renumbered 0..n-1, and skipped_frames() lists
// them by their position among all frames, with the file and why; every remaining frame reads.
TEST(CorruptFrames, SkipBadFramesLeavesThemOutAndListsThem) {
  TumFixture fx;
  fx.n = 5;
  fx.dir = testing::ScratchDir() / "seq";
  fx.Write();
  const std::string mid = testing::Sec(fx.depth_t[2]) + ".png", last = testing::Sec(fx.rgb_t[4]) + ".png";
  Damage(fx.dir / "depth" / mid, DepthDamage::kEightBit);
  Truncate(fx.dir / "rgb" / last, 40);
  ASSERT_FALSE(OpenDataset(fx.dir).ok());
  OpenOptions skip;
  skip.skip_bad_frames = true;
  auto src = OpenDataset(fx.dir, skip);
  ASSERT_TRUE(src.ok()) << src.status().message();
  ASSERT_EQ((*src)->size(), 3u);
  const auto& skipped = (*src)->skipped_frames();
  ASSERT_EQ(skipped.size(), 2u);
  EXPECT_EQ(skipped[0].index, 2u);
  EXPECT_EQ(skipped[0].file, fx.dir / "depth" / mid);
  EXPECT_TRUE(Contains(skipped[0].reason, "depth/" + mid + ": 8-bit image")) << skipped[0].reason;
  EXPECT_EQ(skipped[1].index, 4u);
  EXPECT_EQ(skipped[1].file, fx.dir / "rgb" / last);
  EXPECT_TRUE(Contains(skipped[1].reason, "rgb/" + last)) << skipped[1].reason;
  for (size_t i = 0; i < 3; ++i) {
    auto f = (*src)->Read(i);
    ASSERT_TRUE(f.ok()) << f.status().message();
    EXPECT_EQ(f->index, i);
  }
  EXPECT_EQ((*src)->frame_name(2), testing::Sec(fx.rgb_t[3]));  // frame 3 of 5: the one after the middle
  // Every frame bad: an error saying so.
  for (double t : fx.depth_t) Damage(fx.dir / "depth" / (testing::Sec(t) + ".png"), DepthDamage::kText);
  auto none = OpenDataset(fx.dir, skip);
  ASSERT_FALSE(none.ok());
  EXPECT_TRUE(Contains(none.status().message(), "every frame was skipped")) << none.status().message();
}

// The frame sampled at open (the middle one) damaged: opening fails naming it.
TEST(CorruptFrames, SampledDepthOfTheWrongTypeFailsTheOpen) {
  TumFixture fx;
  fx.n = 5;
  fx.dir = testing::ScratchDir() / "seq";
  fx.Write();
  const std::string name = testing::Sec(fx.depth_t[2]) + ".png";
  Damage(fx.dir / "depth" / name, DepthDamage::kEightBit);
  auto src = OpenDataset(fx.dir);
  ASSERT_FALSE(src.ok());
  EXPECT_TRUE(Contains(src.status().message(), name + ": 8-bit image, expected 16-bit depth (CV_16U) of 32x24"))
      << src.status().message();
  EXPECT_TRUE(Contains(src.status().message(), "[depth_format]")) << src.status().message();
}

// A colour JPEG cut short: an error naming the file before libjpeg warns ("Premature end of JPEG
// file") and hands back a grey-filled image.
TEST(CorruptFrames, TruncatedColorJpegIsAnErrorNamingTheFile) {
  TumFixture fx;
  fx.n = 5;
  fx.w = 64;
  fx.h = 48;
  fx.dir = testing::ScratchDir() / "seq";
  fx.Write();
  // Colour as JPEG: rgb.txt lists .jpg files.
  std::string rgb = ReadText(fx.dir / "rgb.txt");
  for (size_t pos; (pos = rgb.find(".png")) != std::string::npos;) rgb.replace(pos, 4, ".jpg");
  WriteText(fx.dir / "rgb.txt", rgb);
  for (double t : fx.rgb_t) {
    cv::Mat m(fx.h, fx.w, CV_8UC3);
    cv::randu(m, 0, 255);
    ASSERT_TRUE(cv::imwrite((fx.dir / "rgb" / (testing::Sec(t) + ".jpg")).string(), m));
  }
  const std::string name = testing::Sec(fx.rgb_t[3]) + ".jpg";
  const fs::path bad = fx.dir / "rgb" / name;
  Truncate(bad, ReadText(bad).size() / 2);
  auto src = OpenDataset(fx.dir);
  ASSERT_TRUE(src.ok()) << src.status().message();
  ::testing::internal::CaptureStderr();
  auto f = (*src)->Read(3);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "") << "libjpeg printed its own line";
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().code(), StatusCode::kParseError);
  EXPECT_TRUE(Contains(f.status().message(), "rgb/" + name + ": truncated JPEG")) << f.status().message();
  const auto found = (*src)->VerifyFrameFiles();
  EXPECT_NE(FindError(found, "unreadable_file", name), nullptr) << Join(found);
  // The last frame is decoded by the summary too: damaged, it is reported once.
  Truncate(fx.dir / "rgb" / (testing::Sec(fx.rgb_t[4]) + ".jpg"), 300);
  auto summary = datasets::SummarizeDataset(**src);
  ASSERT_TRUE(summary.ok());
  const auto* d = FindError(summary->diagnostics, "unreadable_file", name);
  ASSERT_NE(d, nullptr) << Join(summary->diagnostics);
  EXPECT_TRUE(Contains(d->message, "2 files in all")) << d->message;
}

// Colour of another size than the rest is found by the file check too (from the header).
TEST(CorruptFrames, ColorOfAnotherSizeIsFoundWithoutDecoding) {
  TumFixture fx;
  fx.n = 4;
  fx.dir = testing::ScratchDir() / "seq";
  fx.Write();
  const std::string name = testing::Sec(fx.rgb_t[1]) + ".png";
  testing::WriteColorPng(fx.dir / "rgb" / name, 16, 12, 1);
  auto src = OpenDataset(fx.dir);
  ASSERT_TRUE(src.ok());
  const auto found = (*src)->VerifyFrameFiles();
  const auto* d = FindError(found, "resolution_mismatch", name);
  ASSERT_NE(d, nullptr) << Join(found);
  EXPECT_TRUE(Contains(d->message, "image is 16x12, expected 32x24")) << d->message;
  EXPECT_EQ((*src)->Read(1).status().code(), StatusCode::kFailedPrecondition);
}

// A 7-Scenes sequence: colour and depth PNGs (depth not registered to colour), one
// camera-to-world pose file per frame.
struct SevenScenesFixture {
  fs::path dir;
  int n = 4, w = 32, h = 24;
  void Write() {
    WriteText(dir / "camera-intrinsics.txt", "585 0 16\n0 585 12\n0 0 1\n");
    for (int i = 0; i < n; ++i) {
      char stem[32];
      std::snprintf(stem, sizeof(stem), "frame-%06d", i);
      testing::WriteColorPng(dir / (std::string(stem) + ".color.png"), w, h, i);
      testing::WriteDepthPng(dir / (std::string(stem) + ".depth.png"), w, h, 1000 + 10 * i);
      WritePose(i, "1 0 0 " + std::to_string(0.1 * i) + "\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
    }
  }
  fs::path PoseFile(int i) const {
    char name[32];
    std::snprintf(name, sizeof(name), "frame-%06d.pose.txt", i);
    return dir / name;
  }
  void WritePose(int i, const std::string& text) const { WriteText(PoseFile(i), text); }
};

TEST(BadPoses, NonFinite7ScenesPoseIsAnErrorNamingTheFile) {
  SevenScenesFixture fx;
  fx.dir = testing::ScratchDir() / "7scenes" / "seq-01";
  fx.Write();
  ASSERT_TRUE(OpenDataset(fx.dir).ok());
  fx.WritePose(2, "1 0 0 nan\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  auto src = OpenDataset(fx.dir);
  ASSERT_FALSE(src.ok());
  EXPECT_EQ(src.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_TRUE(Contains(src.status().message(), "frame-000002.pose.txt: pose holds NaN/inf")) << src.status().message();
  auto lenient = OpenDataset(fx.dir, testing::LenientOpenOptions());
  ASSERT_TRUE(lenient.ok());
  EXPECT_NE(FindError((*lenient)->diagnostics(), "gt_non_finite", "frame-000002.pose.txt"), nullptr)
      << Join((*lenient)->diagnostics());
  // The ground-truth-only path (eval_ate --gt FOLDER) fails the same way.
  auto gt = datasets::ReadGroundTruth(fx.dir);
  ASSERT_FALSE(gt.ok());
  EXPECT_TRUE(Contains(gt.status().message(), "frame-000002.pose.txt")) << gt.status().message();
}

TEST(BadPoses, NonRigid7ScenesPoseIsAnErrorNamingTheFile) {
  SevenScenesFixture fx;
  fx.dir = testing::ScratchDir() / "7scenes" / "seq-01";
  fx.Write();
  fx.WritePose(1, "1.5 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");  // scaled
  fx.WritePose(3, "-1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");   // reflection
  auto src = OpenDataset(fx.dir, testing::LenientOpenOptions());
  ASSERT_TRUE(src.ok());
  const auto* d = FindError((*src)->diagnostics(), "gt_not_rigid", "frame-000001.pose.txt");
  ASSERT_NE(d, nullptr) << Join((*src)->diagnostics());
  EXPECT_TRUE(Contains(d->message, "rotation is not orthonormal")) << d->message;
  EXPECT_TRUE(Contains(d->message, "(and 1 more pose files)")) << d->message;
  EXPECT_FALSE(OpenDataset(fx.dir).ok());
}

TEST(BadPoses, RedwoodLogPoseWithNaNIsAnError) {
  const fs::path dir = testing::ScratchDir() / "redwood";
  std::string log;
  for (int i = 0; i < 3; ++i) {
    char n[16];
    std::snprintf(n, sizeof(n), "%06d", i);
    testing::WriteColorPng(dir / "color" / (std::string(n) + ".png"), 32, 24, i);
    testing::WriteDepthPng(dir / "depth" / (std::string(n) + ".png"), 32, 24, 1000);
    log += std::to_string(i) + " " + std::to_string(i) + " " + std::to_string(i + 1) + "\n";
    log += i == 1 ? "1 0 0 inf\n" : "1 0 0 0\n";
    log += "0 1 0 0\n0 0 1 0\n0 0 0 1\n";
  }
  WriteText(dir / "trajectory.log", log);
  auto src = OpenDataset(dir, testing::LenientOpenOptions());
  ASSERT_TRUE(src.ok()) << src.status().message();
  EXPECT_EQ((*src)->layout(), "redwood");
  const auto* d = FindError((*src)->diagnostics(), "gt_non_finite", "trajectory.log:6");
  ASSERT_NE(d, nullptr) << Join((*src)->diagnostics());
  EXPECT_FALSE(OpenDataset(dir).ok());
}

// 7-Scenes depth is not registered to colour: its size is the depth images' own (agreed by the
// first, middle and last), and one of another size is an error naming it.
TEST(CorruptFrames, UnregisteredDepthOfAnotherSizeIsAnError) {
  SevenScenesFixture fx;
  fx.n = 5;
  fx.dir = testing::ScratchDir() / "7scenes" / "seq-01";
  fx.Write();
  testing::WriteDepthPng(fx.dir / "frame-000001.depth.png", 16, 12, 1000);
  auto src = OpenDataset(fx.dir);
  ASSERT_TRUE(src.ok()) << src.status().message();
  EXPECT_FALSE((*src)->depth_registered_to_color());
  auto f = (*src)->Read(1);
  ASSERT_FALSE(f.ok());
  EXPECT_TRUE(
      Contains(f.status().message(), "frame-000001.depth.png: image is 16x12, expected 16-bit depth (CV_16U) of 32x24"))
      << f.status().message();
  EXPECT_TRUE((*src)->Read(0).ok());
  EXPECT_NE(FindError((*src)->VerifyFrameFiles(), "depth_format", "frame-000001.depth.png"), nullptr);
}

}  // namespace
}  // namespace semslam
