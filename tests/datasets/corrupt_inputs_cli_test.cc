// The tools on corrupt copies of a generated dataset (dataset synth) and of a few 7-Scenes frames:
// one depth PNG replaced by text, cut short, 8-bit or of the wrong size, a colour image cut short,
// a NaN pose, --first_frame past the end. Every tool that reads the file exits 2 naming it.
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fixture.h"
#include "test_paths.h"

namespace semslam {
namespace {

namespace fs = std::filesystem;
using semslam::testing::BinDir;
using semslam::testing::ReadText;
using semslam::testing::RunCommand;
using semslam::testing::WriteText;

std::string Q(const fs::path& p) { return "'" + p.string() + "'"; }
std::string Bin(const char* tool) { return Q(BinDir() / tool); }
bool Contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// A 12-frame synthetic dataset, generated once per test process; each test works on a copy.
fs::path SynthCopy(const fs::path& dest) {
  static const fs::path src = [] {
    const fs::path d = semslam::testing::ScratchRoot() / "synth_source";
    fs::remove_all(d);
    std::string log;
    const int rc = RunCommand(
        Bin("dataset") + " synth --out " + Q(d) + " --frames 12 --width 160 --height 120 --no_progress --quiet", &log);
    EXPECT_EQ(rc, 0) << log;
    return d;
  }();
  fs::copy(src, dest, fs::copy_options::recursive);
  fs::remove(dest / "run.json");
  return dest;
}

// The n-th line's file of a TUM list (rgb.txt / depth.txt), comments skipped.
fs::path ListedFile(const fs::path& dir, const std::string& list, int n) {
  std::istringstream in(ReadText(dir / list));
  std::string line;
  int k = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (k++ == n) return dir / line.substr(line.find(' ') + 1);
  }
  return {};
}

// Runs `cmd`; expects exit code 2 and every part in its output.
void ExpectFails(const std::string& cmd, const std::vector<std::string>& parts) {
  std::string out;
  EXPECT_EQ(RunCommand(cmd, &out), 2) << cmd << "\n" << out;
  for (const auto& p : parts) EXPECT_TRUE(Contains(out, p)) << cmd << "\nexpected '" << p << "' in:\n" << out;
  EXPECT_FALSE(Contains(out, "libpng")) << out;
  EXPECT_FALSE(Contains(out, "Premature end of JPEG")) << out;
}

// Every tool reading the dataset's depth fails naming the damaged file.
void ExpectEveryToolFails(const fs::path& data, const fs::path& work, const std::vector<std::string>& parts) {
  ExpectFails(Bin("vio_run") + " --quiet --dataset " + Q(data) + " --out " + Q(work / "vio"), parts);
  ExpectFails(Bin("fuse_tsdf") + " --quiet --dataset " + Q(data) + " --out " + Q(work / "fuse"), parts);
  ExpectFails(Bin("dataset") + " convert " + Q(data) + " --to tum " + Q(work / "conv") + " --quiet", parts);
  ExpectFails(Bin("dataset") + " info " + Q(data) + " --strict --quiet", parts);
  EXPECT_FALSE(fs::exists(work / "conv"));
}

TEST(CorruptInputsCli, SynthDepthReplacedByText) {
  const fs::path dir = semslam::testing::ScratchDir();
  const fs::path data = SynthCopy(dir / "data");
  const fs::path bad = ListedFile(data, "depth.txt", 4);
  WriteText(bad, "not a PNG\n");
  ExpectEveryToolFails(data, dir, {bad.filename().string() + ": not an image file"});
}

TEST(CorruptInputsCli, SynthDepthCutShort) {
  const fs::path dir = semslam::testing::ScratchDir();
  const fs::path data = SynthCopy(dir / "data");
  const fs::path bad = ListedFile(data, "depth.txt", 4);
  WriteText(bad, ReadText(bad).substr(0, 500));
  ExpectEveryToolFails(data, dir, {bad.filename().string(), "truncated PNG"});
}

TEST(CorruptInputsCli, SynthDepthEightBit) {
  const fs::path dir = semslam::testing::ScratchDir();
  const fs::path data = SynthCopy(dir / "data");
  const fs::path bad = ListedFile(data, "depth.txt", 4);
  ASSERT_TRUE(cv::imwrite(bad.string(), cv::Mat(120, 160, CV_8UC1, cv::Scalar(3))));
  ExpectEveryToolFails(data, dir,
                       {bad.filename().string() + ": 8-bit image, expected 16-bit depth (CV_16U) of 160x120"});
}

TEST(CorruptInputsCli, SynthDepthOfTheWrongSize) {
  const fs::path dir = semslam::testing::ScratchDir();
  const fs::path data = SynthCopy(dir / "data");
  const fs::path bad = ListedFile(data, "depth.txt", 4);
  ASSERT_TRUE(cv::imwrite(bad.string(), cv::Mat(60, 80, CV_16UC1, cv::Scalar(3000))));
  ExpectEveryToolFails(data, dir,
                       {bad.filename().string() + ": image is 80x60, expected 16-bit depth (CV_16U) of 160x120"});
}

TEST(CorruptInputsCli, SynthColorCutShort) {
  const fs::path dir = semslam::testing::ScratchDir();
  const fs::path data = SynthCopy(dir / "data");
  const fs::path bad = ListedFile(data, "rgb.txt", 7);
  WriteText(bad, ReadText(bad).substr(0, ReadText(bad).size() / 2));
  ExpectEveryToolFails(data, dir, {bad.filename().string(), "truncated PNG"});
}

TEST(CorruptInputsCli, FirstFramePastTheEndNamesTheOption) {
  const fs::path dir = semslam::testing::ScratchDir();
  const fs::path data = SynthCopy(dir / "data");
  ExpectFails(Bin("fuse_tsdf") + " --quiet --dataset " + Q(data) + " --out " + Q(dir / "fuse") + " --first_frame 12",
              {"--first_frame 12 is past the end", "it has 12 frames (0 .. 11)"});
}

// A 7-Scenes copy of 6 frames (real Kinect data; read in place, copied to damage).
fs::path SevenScenesCopy(const fs::path& dest) {
  const fs::path src = semslam::testing::SharedDataDir() / "7scenes_redkitchen";
  fs::create_directories(dest);
  fs::copy_file(src / "camera-intrinsics.txt", dest / "camera-intrinsics.txt");
  for (int i = 0; i < 6; ++i) {
    char stem[32];
    std::snprintf(stem, sizeof(stem), "frame-%06d", i);
    for (const char* ext : {".color.jpg", ".depth.png", ".pose.txt"})
      fs::copy_file(src / (std::string(stem) + ext), dest / (std::string(stem) + ext));
  }
  return dest;
}

TEST(CorruptInputsCli, SevenScenesColorJpegCutTo5kB) {
  SEMSLAM_REQUIRE_PATH(semslam::testing::SharedDataDir() / "7scenes_redkitchen");
  const fs::path dir = semslam::testing::ScratchDir();
  const fs::path data = SevenScenesCopy(dir / "7scenes" / "seq-01");
  const fs::path bad = data / "frame-000004.color.jpg";
  WriteText(bad, ReadText(bad).substr(0, 5000));
  ExpectEveryToolFails(data, dir, {"frame-000004.color.jpg: truncated JPEG"});
  // segment (with a real model) reads the colour too.
  const fs::path models = semslam::testing::SharedModelsDir();
  if (fs::exists(models / "espnetv2_voc")) {
    ExpectFails(Bin("segment") + " --quiet --dataset " + Q(data) + " --model_config " +
                    Q(semslam::testing::SourceDir() / "configs" / "models" / "espnetv2_voc.yaml") + " --models_root " +
                    Q(models) + " --out " + Q(dir / "seg"),
                {"frame-000004.color.jpg: truncated JPEG"});
  }
}

TEST(CorruptInputsCli, SevenScenesDepthEightBitAndNaNPose) {
  SEMSLAM_REQUIRE_PATH(semslam::testing::SharedDataDir() / "7scenes_redkitchen");
  const fs::path dir = semslam::testing::ScratchDir();
  const fs::path data = SevenScenesCopy(dir / "7scenes" / "seq-01");
  const fs::path bad = data / "frame-000001.depth.png";
  ASSERT_TRUE(cv::imwrite(bad.string(), cv::Mat(480, 640, CV_8UC1, cv::Scalar(3))));
  ExpectEveryToolFails(data, dir, {"frame-000001.depth.png: 8-bit image, expected 16-bit depth (CV_16U) of 640x480"});
  fs::copy_file(semslam::testing::SharedDataDir() / "7scenes_redkitchen" / "frame-000001.depth.png", bad,
                fs::copy_options::overwrite_existing);
  std::string pose = ReadText(data / "frame-000003.pose.txt");
  pose.replace(0, pose.find_first_of(" \t"), "nan");
  WriteText(data / "frame-000003.pose.txt", pose);
  ExpectEveryToolFails(data, dir, {"frame-000003.pose.txt: pose holds NaN/inf"});
}

}  // namespace
}  // namespace semslam
