// The paths of issue 15 that run through libs/datasets, walked with the tools as the docs show:
// `dataset convert --first_frame/--stride/--max_frames`, `vio_run --first_frame/--stride`, and the
// generic posed RGB-D folder (images/, depth/, K.txt, poses.txt) read by `dataset info` and fused
// by `fuse_tsdf`. Everything here is built from `dataset synth`, so no shared data is needed.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "semslam/core/file_util.h"
#include "semslam/datasets/dataset_ops.h"
#include "semslam/datasets/frame_selection.h"
#include "semslam/datasets/frame_source.h"
#include "semslam/io/image_io.h"
#include "semslam/io/ply.h"
#include "semslam/io/trajectory_io.h"
#include "test_paths.h"

namespace semslam {
namespace {

namespace fs = std::filesystem;
using datasets::OpenDataset;

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A small synth dataset (the docs' `dataset synth --out DIR --frames N`), made once per process.
const fs::path& Synth() {
  static const fs::path dir = [] {
    const fs::path d = semslam::testing::ScratchRoot() / "paths_synth";
    fs::remove_all(d);
    fs::create_directories(d.parent_path());
    std::string log;
    const int rc = semslam::testing::RunCommand(
        testing::ToolPath("dataset") + " synth --out " + testing::ShellQuoted(d) + " --frames 24 --width 160 --height 120 --no_progress --quiet", &log);
    EXPECT_EQ(rc, 0) << log;
    return d;
  }();
  return dir;
}

TEST(FrameSelection, IndicesFirstStrideMax) {
  auto all = datasets::SelectFrameIndices({}, 4, "d");
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(*all, (std::vector<size_t>{0, 1, 2, 3}));
  auto some = datasets::SelectFrameIndices({2, 3, 3}, 20, "d");
  ASSERT_TRUE(some.ok());
  EXPECT_EQ(*some, (std::vector<size_t>{2, 5, 8}));
  auto tail = datasets::SelectFrameIndices({5, 4, 0}, 12, "d");
  ASSERT_TRUE(tail.ok());
  EXPECT_EQ(*tail, (std::vector<size_t>{5, 9}));
  auto past = datasets::SelectFrameIndices({12, 1, 0}, 12, "ds");
  ASSERT_FALSE(past.ok());
  EXPECT_EQ(past.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(past.status().message().find("--first_frame 12 is past the end of ds: it has 12 frames (0 .. 11)"),
            std::string::npos)
      << past.status().message();
  EXPECT_FALSE(datasets::SelectFrameIndices({0, 0, 0}, 12, "d").ok());
}

// dataset convert SYNTH OUT --first_frame 2 --stride 3 --max_frames 3 holds frames 2, 5, 8 of the
// input, bit for bit (synth depth is 5000/m, as the TUM copy), with their GT; GT and IMU cover the
// selected span.
TEST(DatasetPaths, ConvertWithFirstFrameStrideMaxFramesRoundTripsTheSelectedFrames) {
  const fs::path out = semslam::testing::ScratchDir() / "tum";
  std::string log;
  ASSERT_EQ(semslam::testing::RunCommand(testing::ToolPath("dataset") + " convert " + testing::ShellQuoted(Synth()) + " " + testing::ShellQuoted(out) +
                                             " --first_frame 2 --stride 3 --max_frames 3 --quiet",
                                         &log),
            0)
      << log;
  auto a = OpenDataset(Synth());
  auto b = OpenDataset(out);
  ASSERT_TRUE(a.ok()) << a.status().message();
  ASSERT_TRUE(b.ok()) << b.status().message();
  const auto& src = **a;
  const auto& copy = **b;
  ASSERT_EQ(copy.size(), 3u);
  datasets::ReadOptions ro;
  ro.imu = false;
  const size_t picked[] = {2, 5, 8};
  for (size_t k = 0; k < 3; ++k) {
    auto fa = src.Read(picked[k], ro);
    auto fb = copy.Read(k, ro);
    ASSERT_TRUE(fa.ok() && fb.ok()) << k;
    EXPECT_EQ(fb->t_ns, fa->t_ns) << k;
    EXPECT_EQ(fb->name, fa->name) << k;
    EXPECT_TRUE(fb->color == fa->color) << k;
    ASSERT_EQ(fb->depth.num_pixels(), fa->depth.num_pixels());
    size_t bad = 0;
    for (size_t p = 0; p < fa->depth.num_pixels(); ++p)
      if (std::abs(fa->depth.data()[p] - fb->depth.data()[p]) > 1e-6f) ++bad;
    EXPECT_EQ(bad, 0u) << k;
    ASSERT_TRUE(fa->gt_world_from_cam && fb->gt_world_from_cam) << k;
    EXPECT_LT(TranslationDistance(*fa->gt_world_from_cam, *fb->gt_world_from_cam), 1e-6) << k;
  }
  // GT and IMU: trimmed to the selected frames' span, which they still cover.
  ASSERT_TRUE(copy.ground_truth().has_value());
  EXPECT_LT(copy.ground_truth()->size(), src.ground_truth()->size());
  EXPECT_LE(copy.ground_truth()->start_ns(), src.stamp(2));
  EXPECT_GE(copy.ground_truth()->end_ns(), src.stamp(8));
  if (src.has_imu()) {
    ASSERT_TRUE(copy.has_imu());
    EXPECT_LT(copy.imu().size(), src.imu().size());
    EXPECT_LE(copy.imu().front().t_ns, src.stamp(2));
    EXPECT_GE(copy.imu().back().t_ns, src.stamp(8));
  }
  // run.json records the selection as options (a valid --config).
  const auto run = nlohmann::json::parse(ReadText(out / "run.json"), nullptr, false);
  ASSERT_FALSE(run.is_discarded());
  EXPECT_EQ(run["options"]["first_frame"], 2);
  EXPECT_EQ(run["options"]["stride"], 3);
  EXPECT_EQ(run["options"]["max_frames"], 3);
}

TEST(DatasetPaths, ConvertFirstFramePastTheEndExitsTwoNamingTheOption) {
  const fs::path out = semslam::testing::ScratchDir() / "tum";
  std::string log;
  EXPECT_EQ(semslam::testing::RunCommand(testing::ToolPath("dataset") + " convert " + testing::ShellQuoted(Synth()) + " " + testing::ShellQuoted(out) + " --first_frame 24",
                                         &log),
            2)
      << log;
  EXPECT_NE(log.find("--first_frame 24 is past the end"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(semslam::testing::RunCommand(testing::ToolPath("dataset") + " convert " + testing::ShellQuoted(Synth()) + " " + testing::ShellQuoted(out) + " --stride 0", &log),
            2)
      << log;
  EXPECT_NE(log.find("stride"), std::string::npos) << log;
}

// vio_run --dataset SYNTH --out DIR --first_frame 3 --stride 2 --max_frames 8: trajectory.txt
// holds the poses of frames 3, 5, ..., 17 only, at their stamps.
TEST(DatasetPaths, VioRunFirstFrameAndStrideWritePosesOnlyForTheSelectedFrames) {
  const fs::path out = semslam::testing::ScratchDir() / "vio";
  std::string log;
  ASSERT_EQ(semslam::testing::RunCommand(testing::ToolPath("vio_run") + " --dataset " + testing::ShellQuoted(Synth()) + " --out " + testing::ShellQuoted(out) +
                                             " --first_frame 3 --stride 2 --max_frames 8 --quiet",
                                         &log),
            0)
      << log;
  auto src = OpenDataset(Synth());
  ASSERT_TRUE(src.ok());
  auto traj = io::ReadTrajectory(out / "trajectory.txt");
  ASSERT_TRUE(traj.ok()) << traj.status().message();
  ASSERT_EQ(traj->size(), 8u);
  for (size_t k = 0; k < 8; ++k) EXPECT_EQ(traj->stamp(k), (*src)->stamp(3 + 2 * k)) << k;
  const auto run = nlohmann::json::parse(ReadText(out / "run.json"), nullptr, false);
  ASSERT_FALSE(run.is_discarded());
  EXPECT_EQ(run["options"]["first_frame"], 3);
  EXPECT_EQ(run["options"]["stride"], 2);
  // Past the end: exit 2 naming the option, as fuse_tsdf.
  EXPECT_EQ(semslam::testing::RunCommand(
                testing::ToolPath("vio_run") + " --dataset " + testing::ShellQuoted(Synth()) + " --out " + testing::ShellQuoted(out.string() + "2") + " --first_frame 99",
                &log),
            2)
      << log;
  EXPECT_NE(log.find("--first_frame 99 is past the end"), std::string::npos) << log;
}

// A posed RGB-D folder as docs/datasets.md describes it, written from the synth dataset: colour
// images/NNNNN.png, depth/NNNNN.png in millimetres, K.txt, poses.txt (camera-to-world, row-major).
void WritePosedRgbdFolder(const datasets::FrameSource& src, const fs::path& dir, size_t extra_poses = 0) {
  fs::create_directories(dir / "images");
  fs::create_directories(dir / "depth");
  const Camera& k = src.camera();
  std::ofstream kf(dir / "K.txt");
  kf.precision(17);
  kf << k.fx << " 0 " << k.cx << "\n0 " << k.fy << " " << k.cy << "\n0 0 1\n";
  std::ofstream poses(dir / "poses.txt");
  poses.precision(17);
  datasets::ReadOptions ro;
  ro.imu = false;
  for (size_t i = 0; i < src.size(); ++i) {
    auto f = src.Read(i, ro);
    ASSERT_TRUE(f.ok());
    char name[16];
    std::snprintf(name, sizeof(name), "%05zu", 90 + i);
    ASSERT_TRUE(io::WriteColorImage(dir / "images" / (std::string(name) + ".png"), f->color).ok());
    ASSERT_TRUE(io::WriteDepthPng(dir / "depth" / (std::string(name) + ".png"), f->depth, 1000.0).ok());
    ASSERT_TRUE(f->gt_world_from_cam);
    const Eigen::Matrix4d m = f->gt_world_from_cam->ToMatrix();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) poses << m(r, c) << ((r == 3 && c == 3) ? "\n" : " ");
  }
  for (size_t e = 0; e < extra_poses; ++e) poses << "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n";
}

TEST(DatasetPaths, PosedRgbdFrameNumberBeyondTheStampRangeIsNamed) {
  auto src = OpenDataset(Synth());
  ASSERT_TRUE(src.ok());
  const fs::path dir = semslam::testing::ScratchDir() / "posed_big_number";
  WritePosedRgbdFolder(**src, dir);
  // Frame 10^15 would be 3.3e13 s at 30 fps: beyond the stamp range, once an int64 overflow.
  for (const char* sub : {"images", "depth"}) fs::rename(dir / sub / "00090.png", dir / sub / "1000000000000000.png");
  const auto posed = OpenDataset(dir);
  ASSERT_FALSE(posed.ok());
  const std::string m = posed.status().message();
  EXPECT_NE(m.find("1000000000000000.png"), std::string::npos) << m;
  EXPECT_NE(m.find("out of range"), std::string::npos) << m;
}

TEST(DatasetPaths, PosedRgbdFolderIsReadByDatasetInfoAndFusedByFuseTsdf) {
  auto src = OpenDataset(Synth());
  ASSERT_TRUE(src.ok());
  const fs::path scratch = semslam::testing::ScratchDir();
  const fs::path dir = scratch / "posed";
  WritePosedRgbdFolder(**src, dir);
  std::string out;
  ASSERT_EQ(semslam::testing::RunCommand(testing::ToolPath("dataset") + " info " + testing::ShellQuoted(dir) + " --json --quiet 2>/dev/null", &out), 0)
      << out;
  const auto j = nlohmann::json::parse(out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << out;
  EXPECT_EQ(j["layout"], "posed_rgbd");
  EXPECT_EQ(j["frames"], 24);
  EXPECT_EQ(j["resolution"], nlohmann::json::array({160, 120}));
  EXPECT_DOUBLE_EQ(j["camera"]["fx"].get<double>(), (*src)->camera().fx);
  EXPECT_DOUBLE_EQ(j["depth"]["units_per_metre"].get<double>(), 1000.0);
  EXPECT_EQ(j["ground_truth"]["frames_with_gt"], 24);

  // Poses are camera-to-world, depth millimetres: the frames' GT and depth match the synth's.
  auto posed = OpenDataset(dir);
  ASSERT_TRUE(posed.ok()) << posed.status().message();
  datasets::ReadOptions ro;
  ro.imu = false;
  for (size_t i : {size_t{0}, size_t{11}, size_t{23}}) {
    auto fa = (*src)->Read(i, ro);
    auto fb = (*posed)->Read(i, ro);
    ASSERT_TRUE(fa.ok() && fb.ok()) << i;
    char name[16];
    std::snprintf(name, sizeof(name), "%05zu", 90 + i);
    EXPECT_EQ(fb->name, name);
    ASSERT_TRUE(fb->gt_world_from_cam);
    EXPECT_LT(TranslationDistance(*fa->gt_world_from_cam, *fb->gt_world_from_cam), 1e-9) << i;
    EXPECT_LT(RotationDistanceRad(*fa->gt_world_from_cam, *fb->gt_world_from_cam), 1e-9) << i;
    size_t bad = 0;
    for (size_t p = 0; p < fa->depth.num_pixels(); ++p)
      if (std::abs(fa->depth.data()[p] - fb->depth.data()[p]) > 0.0006f) ++bad;
    EXPECT_EQ(bad, 0u) << i;
  }

  // fuse_tsdf --dataset FOLDER --voxel_size_m V --truncation_m T --out DIR (the docs' interface).
  const fs::path mesh_dir = scratch / "mesh";
  ASSERT_EQ(semslam::testing::RunCommand(testing::ToolPath("fuse_tsdf") + " --dataset " + testing::ShellQuoted(dir) +
                                             " --voxel_size_m 0.05 --truncation_m 0.2 --quiet --out " + testing::ShellQuoted(mesh_dir),
                                         &out),
            0)
      << out;
  auto mesh = io::ReadPly(mesh_dir / "mesh.ply");
  ASSERT_TRUE(mesh.ok()) << mesh.status().message();
  EXPECT_GT(mesh->vertices.size(), 100u);
}

// datasets::WritePosedRgbdFolder (what mvs_depth writes as OUT/posed_rgbd): poses.txt follows the
// reader's frame order (natural: "1.5" < "2.5" < "10.5", where a listing puts "10.5" second), not the
// order given, and a
// PFM depth is read in metres: 70 m (beyond 16-bit millimetres) kept, NaN and negative invalid.
TEST(DatasetPaths, WrittenPosedRgbdFolderKeepsEachNamesPoseAndPfmDepthInMetres) {
  auto src = OpenDataset(Synth());
  ASSERT_TRUE(src.ok());
  const fs::path dir = semslam::testing::ScratchDir();
  datasets::ReadOptions ro;
  ro.imu = false;
  ro.depth = false;
  std::vector<datasets::PosedRgbdView> views;
  const std::vector<std::string> names = {"10.5", "2.5", "1.5"};
  for (size_t k = 0; k < names.size(); ++k) {
    auto f = (*src)->Read(k * 5, ro);
    ASSERT_TRUE(f.ok());
    DepthImage d(f->color.width(), f->color.height(), 1, 70.0f + static_cast<float>(k));
    d.data()[0] = std::nanf("");
    d.data()[1] = -2.0f;
    const fs::path pfm = dir / "maps" / (names[k] + ".pfm");
    fs::create_directories(pfm.parent_path());
    ASSERT_TRUE(io::WriteFloatPfm(pfm, d).ok());
    views.push_back({names[k], f->color, pfm, *f->gt_world_from_cam});
  }
  ASSERT_TRUE(datasets::WritePosedRgbdFolder(dir / "posed", (*src)->camera(), views).ok());
  auto posed = OpenDataset(dir / "posed");
  ASSERT_TRUE(posed.ok()) << posed.status().message();
  EXPECT_EQ((*posed)->layout(), "posed_rgbd");
  EXPECT_EQ((*posed)->depth_units_per_metre(), 1.0);  // float metres
  for (const auto& d : (*posed)->diagnostics()) EXPECT_NE(d.code, "depth_scale_implausible") << d.message;
  ASSERT_EQ((*posed)->size(), 3u);
  ro.depth = true;
  const std::vector<size_t> expected_view = {2, 1, 0};  // 1.5, 2.5, 10.5 (natural order)
  for (size_t i = 0; i < 3; ++i) {
    const datasets::PosedRgbdView& v = views[expected_view[i]];
    auto f = (*posed)->Read(i, ro);
    ASSERT_TRUE(f.ok()) << f.status().message();
    EXPECT_EQ(f->name, v.name);
    ASSERT_TRUE(f->gt_world_from_cam);
    EXPECT_LT(TranslationDistance(v.world_from_cam, *f->gt_world_from_cam), 1e-12) << v.name;
    EXPECT_LT(RotationDistanceRad(v.world_from_cam, *f->gt_world_from_cam), 1e-12) << v.name;
    EXPECT_EQ(f->depth.data()[0], 0.0f);
    EXPECT_EQ(f->depth.data()[1], 0.0f);
    EXPECT_EQ(f->depth.data()[2], 70.0f + static_cast<float>(expected_view[i]));
  }
  // Two names of one frame number: the reader would keep one, so the writer refuses.
  std::vector<datasets::PosedRgbdView> clash = {views[0], views[1]};
  clash[0].name = "7";
  clash[1].name = "0007";
  const Status st = datasets::WritePosedRgbdFolder(dir / "clash", (*src)->camera(), clash);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("same frame number"), std::string::npos) << st.message();
}

// poses.txt longer than images/ (a window copied out of a longer sequence): the frames are read,
// without ground truth and with a warning that says why, never with guessed poses.
TEST(DatasetPaths, PosedRgbdFolderWithMorePosesThanImagesHasNoGroundTruthAndSaysWhy) {
  auto src = OpenDataset(Synth());
  ASSERT_TRUE(src.ok());
  const fs::path dir = semslam::testing::ScratchDir() / "posed";
  WritePosedRgbdFolder(**src, dir, 3);
  std::string out;
  ASSERT_EQ(semslam::testing::RunCommand(testing::ToolPath("dataset") + " info " + testing::ShellQuoted(dir), &out), 0) << out;
  EXPECT_NE(out.find("layout      posed_rgbd"), std::string::npos) << out;
  EXPECT_NE(out.find("poses.txt holds 27 poses for 24 images"), std::string::npos) << out;
  EXPECT_NE(out.find("[gt_count_mismatch]"), std::string::npos) << out;
  auto posed = OpenDataset(dir);
  ASSERT_TRUE(posed.ok()) << posed.status().message();
  EXPECT_FALSE((*posed)->ground_truth().has_value());
  // A pose that is not rigid is an error naming file:line (line 3: the third image's pose).
  std::string lines;
  for (size_t i = 0; i < 24; ++i)
    lines += i == 2 ? "2 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n" : "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n";
  std::ofstream(dir / "poses.txt") << lines;
  auto bad = OpenDataset(dir);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("poses.txt:3"), std::string::npos) << bad.status().message();
}

}  // namespace
}  // namespace semslam
