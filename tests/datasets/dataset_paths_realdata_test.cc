// The shared hololens_dvmvs sample (DeepVideoMVS HoloLens window, ../shared/data/README.md) through
// the generic posed RGB-D layout: `dataset info` reads the folder as it is, and `fuse_tsdf` fuses
// the window with the poses its README names (selected_frames_poses.txt).
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "semslam/core/file_util.h"
#include "semslam/datasets/frame_source.h"
#include "semslam/io/ply.h"
#include "test_paths.h"

namespace semslam {
namespace {

namespace fs = std::filesystem;

std::string Bin(const std::string& tool) { return (semslam::testing::BinDir() / tool).string(); }
std::string Q(const fs::path& p) { return "'" + p.string() + "'"; }
fs::path Hololens() { return semslam::testing::SharedDataDir() / "hololens_dvmvs"; }
fs::path HololensSequence() { return Hololens() / "sample-data" / "hololens-dataset" / "000"; }

nlohmann::json InfoJson(const fs::path& dir) {
  std::string out;
  const int rc = semslam::testing::RunCommand(Bin("dataset") + " info " + Q(dir) + " --json --quiet 2>/dev/null", &out);
  EXPECT_EQ(rc, 0) << out;
  auto j = nlohmann::json::parse(out, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << out;
  return j;
}

// `dataset info ../shared/data/hololens_dvmvs/sample-data/hololens-dataset/000`: 30 frames of
// 540x360 with K.txt's intrinsics and millimetre depth; its poses.txt is the whole sequence's
// (373 lines for 30 images), so the frames come without ground truth and a warning says why.
TEST(HololensDvmvs, DatasetInfoReadsTheSampleFolder) {
  SEMSLAM_REQUIRE_PATH(HololensSequence());
  const auto j = InfoJson(HololensSequence());
  EXPECT_EQ(j["layout"], "posed_rgbd");
  EXPECT_EQ(j["frames"], 30);
  EXPECT_EQ(j["resolution"], nlohmann::json::array({540, 360}));
  EXPECT_NEAR(j["camera"]["fx"].get<double>(), 495.5678, 1e-3);
  EXPECT_NEAR(j["camera"]["cy"].get<double>(), 169.1941, 1e-3);
  EXPECT_EQ(j["depth"]["units_per_metre"], 1000.0);
  // README: 39-67 % valid, 0.89-7.39 m.
  EXPECT_GT(j["depth"]["valid_fraction"].get<double>(), 0.3);
  EXPECT_GE(j["depth"]["min_m"].get<double>(), 0.85);
  EXPECT_LE(j["depth"]["max_m"].get<double>(), 7.5);
  EXPECT_EQ(j["ground_truth"]["frames_with_gt"], 0);
  bool mismatch = false;
  for (const auto& d : j["diagnostics"]) {
    EXPECT_NE(d["severity"], "error") << d.dump();
    if (d["code"] == "gt_count_mismatch") {
      mismatch = true;
      EXPECT_NE(d["message"].get<std::string>().find("373 poses for 30 images"), std::string::npos) << d.dump();
    }
  }
  EXPECT_TRUE(mismatch) << j["diagnostics"].dump();
}

// The window as a self-contained posed RGB-D folder (its images/, depth/ and K.txt, and the 30
// poses selected_frames_poses.txt gives, in frame order): `dataset info` finds GT for every frame
// and `fuse_tsdf --dataset DIR --voxel_size_m 0.04 --truncation_m 0.16 --out OUT` fuses it.
TEST(HololensDvmvs, FuseTsdfFusesTheWindowWithItsPoses) {
  SEMSLAM_REQUIRE_PATH(Hololens() / "selected_frames_poses.txt");
  const fs::path scratch = semslam::testing::ScratchDir();
  const fs::path dir = scratch / "hololens";
  fs::create_directories(dir);
  for (const char* n : {"images", "depth", "K.txt"}) fs::create_symlink(HololensSequence() / n, dir / n);
  std::ifstream in(Hololens() / "selected_frames_poses.txt");
  std::ofstream poses(dir / "poses.txt");
  std::string line;
  size_t lines = 0;
  while (std::getline(in, line)) {
    const auto tok = SplitWhitespace(line);
    if (tok.empty() || tok[0][0] == '#') continue;
    ASSERT_EQ(tok.size(), 18u) << line;  // name, line index in poses.txt, 16 numbers
    for (size_t k = 2; k < 18; ++k) poses << tok[k] << (k == 17 ? "\n" : " ");
    ++lines;
  }
  poses.close();
  ASSERT_EQ(lines, 30u);
  const auto j = InfoJson(dir);
  EXPECT_EQ(j["layout"], "posed_rgbd");
  EXPECT_EQ(j["ground_truth"]["frames_with_gt"], 30);

  const fs::path out = scratch / "mesh";
  std::string log;
  ASSERT_EQ(semslam::testing::RunCommand(Bin("fuse_tsdf") + " --dataset " + Q(dir) +
                                             " --voxel_size_m 0.04 --truncation_m 0.16 --quiet --out " + Q(out),
                                         &log),
            0)
      << log;
  auto mesh = io::ReadPly(out / "mesh.ply");
  ASSERT_TRUE(mesh.ok()) << mesh.status().message();
  EXPECT_GT(mesh->vertices.size(), 1000u);
}

}  // namespace
}  // namespace semslam
