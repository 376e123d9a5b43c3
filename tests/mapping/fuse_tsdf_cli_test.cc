// End-to-end tests of the fuse_tsdf tool on a small synthetic dataset written here (synth layout,
// analytic depth of a floor, a wall and a box), including the bad-input errors.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "analytic_dataset.h"
#include "analytic_scene.h"
#include "semslam/core/file_util.h"
#include "semslam/core/trajectory.h"
#include "semslam/io/calibration_io.h"
#include "semslam/io/image_io.h"
#include "semslam/io/ply.h"
#include "semslam/io/segmentation_folder.h"
#include "semslam/io/trajectory_io.h"
#include "semslam/io/transform_io.h"
#include "semslam/mapping/map_io.h"
#include "test_paths.h"

namespace semslam::mapping {
namespace {
namespace fs = std::filesystem;

std::string Tool() { return (testing::BinDir() / "fuse_tsdf").string(); }

TEST(FuseTsdfCli, AcceptanceInterfaceWritesAnAccurateMesh) {
  const fs::path dir = testing::ScratchDir();
  const Scene scene;
  WriteDataset(dir / "data", scene);
  std::string out;
  const int rc = testing::RunCommand(Tool() + " --dataset " + (dir / "data").string() +
                                         " --voxel_size_m 0.04 --truncation_m 0.12 --max_depth_m 6 --quiet --out " +
                                         (dir / "out").string(),
                                     &out);
  ASSERT_EQ(rc, 0) << out;
  auto mesh = io::ReadPly(dir / "out" / "mesh.ply");
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  ASSERT_GT(mesh->num_faces(), 1000u);
  EXPECT_TRUE(mesh->has_colors());
  EXPECT_FALSE(mesh->has_labels());
  std::vector<double> err;
  for (const auto& v : mesh->vertices) err.push_back(scene.SurfaceDistance(v.cast<double>()) / 0.04);
  std::sort(err.begin(), err.end());
  EXPECT_LT(err[err.size() / 2], 0.05);
  EXPECT_TRUE(fs::exists(dir / "out" / "labels.csv"));
  auto run = ReadFileToString(dir / "out" / "run.json");
  ASSERT_TRUE(run.ok());
  const auto j = nlohmann::json::parse(*run);
  EXPECT_EQ(j["results"]["frames_fused"].get<int>(), 6);
  EXPECT_TRUE(j["timings"].contains("integrate"));
  EXPECT_TRUE(j["timings"].contains("read"));
  EXPECT_TRUE(j["timings"].contains("mesh"));
  EXPECT_GT(j["peak_rss_mb"].get<double>(), 0.0);
  // run.json "options" is the FuseTsdfOptions JSON (a valid --config); the resolved truncation is a result.
  EXPECT_DOUBLE_EQ(j["options"]["integrator"]["truncation_m"].get<double>(), 0.12);
  EXPECT_DOUBLE_EQ(j["results"]["truncation_m"].get<double>(), 0.12);
}

TEST(FuseTsdfCli, LabelsTrajectoryMapAndPointCloud) {
  const fs::path dir = testing::ScratchDir();
  Scene scene;
  scene.box.label = indoor::kPerson;  // a "person" box: skipped by default
  const auto frames = WriteDataset(dir / "data", scene);
  WriteLabels(dir / "seg", frames);
  // A TUM trajectory equal to the ground truth, written by a "peer".
  ASSERT_TRUE(fs::copy_file(dir / "data" / "groundtruth.txt", dir / "traj.txt"));
  std::string out;
  const int rc = testing::RunCommand(
      Tool() + " --dataset " + (dir / "data").string() + " --trajectory " + (dir / "traj.txt").string() + " --labels " +
          (dir / "seg").string() +
          " --voxel_size_m 0.04 --max_depth_m 6 --color_by semantic --save_map --point_cloud --integrator merged"
          " --quiet --out " +
          (dir / "out").string(),
      &out);
  ASSERT_EQ(rc, 0) << out;
  auto mesh = io::ReadPly(dir / "out" / "mesh.ply");
  ASSERT_TRUE(mesh.ok());
  ASSERT_TRUE(mesh->has_labels());
  ASSERT_TRUE(mesh->has_confidences());
  int box = 0;
  for (size_t i = 0; i < mesh->num_vertices(); ++i) {
    const auto& v = mesh->vertices[i];
    if (v.z() > 0.06 && v.x() < 2.3) ++box;  // not floor, not wall: only the skipped box could be here
    if (std::abs(v.z()) < 0.01 && v.x() < 2.0 && v.x() > -0.2 && std::abs(v.y()) > 0.5) {
      EXPECT_EQ(mesh->labels[i], indoor::kFloor);
      EXPECT_EQ(mesh->colors[i], IndoorLabelSet().Color(indoor::kFloor));
    }
  }
  EXPECT_EQ(box, 0);
  auto map = LoadMap(dir / "out" / "map.tsdf");
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  EXPECT_GT(map->num_blocks(), 10u);
  EXPECT_EQ(map->semantic_num_classes(), 20);
  auto cloud = io::ReadPly(dir / "out" / "points.ply");
  ASSERT_TRUE(cloud.ok());
  EXPECT_EQ(cloud->num_faces(), 0u);
  EXPECT_EQ(cloud->num_vertices(), mesh->num_vertices());
}

TEST(FuseTsdfCli, SimplifyToDecimatesTheMeshAndKeepsLabels) {
  const fs::path dir = testing::ScratchDir();
  const Scene scene;
  const auto frames = WriteDataset(dir / "data", scene);
  WriteLabels(dir / "seg", frames);
  std::string out;
  const int rc = testing::RunCommand(Tool() + " --dataset " + (dir / "data").string() + " --labels " +
                                         (dir / "seg").string() +
                                         " --voxel_size_m 0.04 --max_depth_m 6 --simplify_to 3000 --point_cloud"
                                         " --quiet --out " + (dir / "out").string(),
                                     &out);
  ASSERT_EQ(rc, 0) << out;
  auto mesh = io::ReadPly(dir / "out" / "mesh.ply");
  ASSERT_TRUE(mesh.ok());
  ASSERT_TRUE(mesh->has_labels());
  ASSERT_TRUE(mesh->has_confidences());
  ASSERT_TRUE(mesh->has_colors());
  EXPECT_LE(mesh->num_faces(), 3000u);
  const auto j = nlohmann::json::parse(*ReadFileToString(dir / "out" / "run.json"));
  EXPECT_GT(j["results"]["mesh_faces_extracted"].get<size_t>(), 30000u);  // about 10 % kept
  EXPECT_EQ(j["results"]["mesh_faces"].get<size_t>(), mesh->num_faces());
  EXPECT_TRUE(j["timings"].contains("simplify"));
  // Decimation only removes vertices: the surface stays on the analytic scene, labels stay floor/wall/box.
  std::vector<double> err;
  for (size_t i = 0; i < mesh->num_vertices(); ++i) {
    err.push_back(scene.SurfaceDistance(mesh->vertices[i].cast<double>()) / 0.04);
    const auto& v = mesh->vertices[i];
    if (std::abs(v.z()) < 0.01 && v.x() < 2.0 && v.x() > -0.2 && std::abs(v.y()) > 0.5) {
      EXPECT_EQ(mesh->labels[i], indoor::kFloor);
    }
  }
  std::sort(err.begin(), err.end());
  EXPECT_LT(err[err.size() / 2], 0.05);
  auto cloud = io::ReadPly(dir / "out" / "points.ply");
  ASSERT_TRUE(cloud.ok());
  EXPECT_GT(cloud->num_vertices(), mesh->num_vertices());  // the point cloud keeps every vertex
}

TEST(FuseTsdfCli, TrajectoryThatDoesNotCoverTheFramesIsAnError) {
  const fs::path dir = testing::ScratchDir();
  WriteDataset(dir / "data", Scene());
  auto gt = io::ReadTrajectory(dir / "data" / "groundtruth.txt");
  ASSERT_TRUE(gt.ok());
  Trajectory late;
  for (size_t i = 0; i < gt->size(); ++i) ASSERT_TRUE(late.Append(gt->stamp(i) + 100'000'000'000LL, gt->pose(i)).ok());
  ASSERT_TRUE(io::WriteTrajectory(dir / "late.txt", late).ok());
  std::string out;
  const int rc = testing::RunCommand(Tool() + " --dataset " + (dir / "data").string() + " --trajectory " +
                                         (dir / "late.txt").string() + " --quiet --out " + (dir / "out").string(),
                                     &out);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("late.txt"), std::string::npos) << out;
  EXPECT_NE(out.find("no pose for frame"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "out" / "mesh.ply"));
  // Partly covered with --skip_unposed_frames: the covered frames are fused.
  Trajectory part;
  for (size_t i = 0; i < 3; ++i) ASSERT_TRUE(part.Append(gt->stamp(i), gt->pose(i)).ok());
  ASSERT_TRUE(io::WriteTrajectory(dir / "part.txt", part).ok());
  const int rc2 = testing::RunCommand(Tool() + " --dataset " + (dir / "data").string() + " --trajectory " +
                                          (dir / "part.txt").string() +
                                          " --skip_unposed_frames --max_pose_time_diff_s 0.01 --max_depth_m 6" +
                                          " --quiet --out " + (dir / "out2").string(),
                                      &out);
  ASSERT_EQ(rc2, 0) << out;
  const auto j = nlohmann::json::parse(ReadFileToString(dir / "out2" / "run.json").value());
  EXPECT_EQ(j["results"]["frames_fused"].get<int>(), 3);
  EXPECT_EQ(j["results"]["frames_unposed"].get<int>(), 3);
}

TEST(FuseTsdfCli, DepthScaleThatEmptiesTheMapIsAnError) {
  const fs::path dir = testing::ScratchDir();
  WriteDataset(dir / "data", Scene());
  std::string out;
  // 5 units per metre instead of 5000: every depth reads 1000x too far.
  const int rc = testing::RunCommand(Tool() + " --dataset " + (dir / "data").string() +
                                         " --depth_units_per_metre 5 --quiet --out " + (dir / "out").string(),
                                     &out);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find((dir / "data").string()), std::string::npos) << out;
  EXPECT_NE(out.find("map is empty"), std::string::npos) << out;
  EXPECT_NE(out.find("depth scale"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "out" / "mesh.ply"));
}

TEST(FuseTsdfCli, LabelImageOfTheWrongSizeIsAnError) {
  const fs::path dir = testing::ScratchDir();
  const auto frames = WriteDataset(dir / "data", Scene());
  WriteLabels(dir / "seg", frames, /*shrink=*/2);
  std::string out;
  const int rc = testing::RunCommand(Tool() + " --dataset " + (dir / "data").string() + " --labels " +
                                         (dir / "seg").string() + " --quiet --out " + (dir / "out").string(),
                                     &out);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find((dir / "seg" / "labels" / (FrameName(0) + ".png")).string()), std::string::npos) << out;
  EXPECT_NE(out.find("80x60"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "out" / "mesh.ply"));
  // A missing label file is named too (with --frames_without_labels error; by default such a frame is
  // fused as geometry only, issue 15 item 5: tests/mapping/fuse_tsdf_labels_test.cc).
  fs::remove(dir / "seg" / "labels" / (FrameName(1) + ".png"));
  WriteLabels(dir / "seg2", frames);
  fs::remove(dir / "seg2" / "labels" / (FrameName(2) + ".png"));
  const int rc2 = testing::RunCommand(Tool() + " --dataset " + (dir / "data").string() + " --labels " +
                                          (dir / "seg2").string() + " --frames_without_labels error --quiet --out " +
                                          (dir / "out2").string(),
                                      &out);
  EXPECT_EQ(rc2, 2) << out;
  EXPECT_NE(out.find(FrameName(2) + ".png"), std::string::npos) << out;
}

// A segment folder whose frames alternate between two kinds of per-pixel top-3 distributions:
// frames 0, 1, 3, 4 {chair 0.5, sofa 0.45, bed 0.03}, frames 2, 5 {table 0.5, sofa 0.45, bed 0.03};
// labels/ and confidence/ hold their argmax (chair / table, 0.5). Fusing the argmax never measures
// sofa; fusing the distributions, every voxel seen by both kinds of frames is sofa (sofa 0.45^(a+b)
// beats chair 0.5^a (0.02/17)^b and table 0.5^b (0.02/17)^a for a, b >= 1; see mapping_test).
void WriteTopkSegmentFolder(const fs::path& dir, const std::vector<RenderedFrame>& frames, int rows_override = 0) {
  fs::create_directories(dir / "labels");
  fs::create_directories(dir / "confidence");
  fs::create_directories(dir / "topk");
  const int k = 3;
  for (size_t i = 0; i < frames.size(); ++i) {
    const int w = frames[i].depth.width(), h = frames[i].depth.height();
    const uint16_t first = i % 3 != 2 ? indoor::kChair : indoor::kTable;
    const std::string name = FrameName(static_cast<int>(i));
    LabelImage lab(w, h, 1, first);
    LabelImage conf(w, h, 1, static_cast<uint16_t>(std::lround(0.5 * 65535)));
    const int rows = rows_override > 0 ? rows_override : k * h;
    LabelImage ids(w, rows, 1, 0), probs(w, rows, 1, 0);
    const uint16_t plane_ids[k] = {first, indoor::kSofa, indoor::kBed};
    const double plane_probs[k] = {0.5, 0.45, 0.03};
    for (int y = 0; y < rows; ++y)
      for (int x = 0; x < w; ++x) {
        const int plane = std::min(k - 1, y / h);
        ids.at(x, y) = plane_ids[plane];
        probs.at(x, y) = static_cast<uint16_t>(std::lround(plane_probs[plane] * 65535));
      }
    EXPECT_TRUE(io::WriteLabelPng(dir / "labels" / (name + ".png"), lab).ok());
    EXPECT_TRUE(io::WriteLabelPng(dir / "confidence" / (name + ".png"), conf).ok());
    EXPECT_TRUE(io::WriteLabelPng(dir / "topk" / (name + ".ids.png"), ids).ok());
    EXPECT_TRUE(io::WriteLabelPng(dir / "topk" / (name + ".probs.png"), probs).ok());
  }
  EXPECT_TRUE(IndoorLabelSet().WriteCsv(dir / "labels.csv").ok());
}

// Labels of the mesh vertices on the centre of the box top (seen by every view).
std::map<uint16_t, int> BoxTopLabels(const Mesh& mesh) {
  std::map<uint16_t, int> count;
  for (size_t i = 0; i < mesh.num_vertices(); ++i) {
    const auto& v = mesh.vertices[i];
    if (std::abs(v.z() - 0.5) < 0.01 && v.x() > 0.45 && v.x() < 0.75 && std::abs(v.y()) < 0.15) ++count[mesh.labels[i]];
  }
  return count;
}

TEST(FuseTsdfCli, TopkDistributionsAreFusedWhenPresent) {
  const fs::path dir = testing::ScratchDir();
  const auto frames = WriteDataset(dir / "data", Scene());
  WriteTopkSegmentFolder(dir / "seg", frames);
  const std::string base = Tool() + " --dataset " + (dir / "data").string() + " --labels " + (dir / "seg").string() +
                           " --voxel_size_m 0.04 --max_depth_m 6 --quiet";
  std::string out;
  // Argmax only: chair (4 frames) or table, never sofa.
  ASSERT_EQ(testing::RunCommand(base + " --label_source argmax --out " + (dir / "argmax").string(), &out), 0) << out;
  auto argmax_mesh = io::ReadPly(dir / "argmax" / "mesh.ply");
  ASSERT_TRUE(argmax_mesh.ok());
  ASSERT_TRUE(argmax_mesh->has_labels());
  for (uint16_t l : argmax_mesh->labels) ASSERT_NE(l, indoor::kSofa);
  auto top = BoxTopLabels(*argmax_mesh);
  ASSERT_GT(top[indoor::kChair], 50);
  EXPECT_EQ(top.size(), 1u);
  auto j = nlohmann::json::parse(ReadFileToString(dir / "argmax" / "run.json").value());
  EXPECT_EQ(j["results"]["label_source"].get<std::string>(), "argmax");
  // Default (auto): topk/ is present and in labels.csv's ids (no run.json saying --indoor): sofa.
  ASSERT_EQ(testing::RunCommand(base + " --out " + (dir / "auto").string(), &out), 0) << out;
  auto topk_mesh = io::ReadPly(dir / "auto" / "mesh.ply");
  ASSERT_TRUE(topk_mesh.ok());
  top = BoxTopLabels(*topk_mesh);
  ASSERT_GT(top[indoor::kSofa], 50);
  EXPECT_EQ(top.size(), 1u);
  j = nlohmann::json::parse(ReadFileToString(dir / "auto" / "run.json").value());
  EXPECT_EQ(j["results"]["label_source"].get<std::string>(), "topk");
  EXPECT_EQ(j["results"]["topk"].get<int>(), 3);
  EXPECT_EQ(j["options"]["label_source"].get<std::string>(), "auto");
}

TEST(FuseTsdfCli, TopkFromIndoorSegmentRunFallsBackOrFails) {
  const fs::path dir = testing::ScratchDir();
  const auto frames = WriteDataset(dir / "data", Scene());
  WriteTopkSegmentFolder(dir / "seg", frames);
  // segment --indoor: labels/ are indoor ids but topk/ keeps the model's ids (the folder's manifest says so).
  io::SegmentationManifest manifest;
  manifest.model = "espnetv2_voc";
  manifest.indoor_ids = true;
  manifest.topk = 3;
  manifest.confidence = true;
  ASSERT_TRUE(io::SegmentationFolderWriter::Create(dir / "seg", manifest, IndoorLabelSet()).ok());
  const std::string base = Tool() + " --dataset " + (dir / "data").string() + " --labels " + (dir / "seg").string() +
                           " --voxel_size_m 0.04 --max_depth_m 6 --quiet";
  std::string out;
  ASSERT_EQ(testing::RunCommand(base + " --out " + (dir / "auto").string(), &out), 0) << out;
  auto j = nlohmann::json::parse(ReadFileToString(dir / "auto" / "run.json").value());
  EXPECT_EQ(j["results"]["label_source"].get<std::string>(), "argmax");
  ASSERT_FALSE(j["results"]["warnings"].empty());
  EXPECT_NE(j["results"]["warnings"].dump().find("--indoor"), std::string::npos);
  EXPECT_EQ(testing::RunCommand(base + " --label_source topk --out " + (dir / "topk").string(), &out), 2) << out;
  EXPECT_NE(out.find("--indoor"), std::string::npos) << out;
  EXPECT_NE(out.find((dir / "seg" / "segmentation.json").string()), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "topk" / "mesh.ply"));
  // No topk/ folder at all with --label_source topk.
  WriteLabels(dir / "plain", frames);
  EXPECT_EQ(
      testing::RunCommand(Tool() + " --dataset " + (dir / "data").string() + " --labels " + (dir / "plain").string() +
                              " --label_source topk --quiet --out " + (dir / "o").string(),
                          &out),
      2)
      << out;
  EXPECT_NE(out.find("topk/"), std::string::npos) << out;
  EXPECT_EQ(testing::RunCommand(base + " --label_source best --out " + (dir / "o2").string(), &out), 2) << out;
  EXPECT_NE(out.find("best"), std::string::npos) << out;
}

// Folders of the older segment (no segmentation.json): another stage's run.json is never read;
// whether top-k ids are labels.csv's ids comes from the files (labels/ vs top-k plane 0).
TEST(FuseTsdfCli, TopkWithoutManifestDecidesFromTheFiles) {
  const fs::path dir = testing::ScratchDir();
  const auto frames = WriteDataset(dir / "data", Scene());
  WriteTopkSegmentFolder(dir / "seg", frames);
  ASSERT_TRUE(AtomicWriteString(dir / "seg" / "run.json", R"({"tool": "segment", "options": {"indoor": true}})").ok());
  const std::string base = Tool() + " --dataset " + (dir / "data").string() + " --voxel_size_m 0.04 --max_depth_m 6 --quiet";
  std::string out;
  ASSERT_EQ(testing::RunCommand(base + " --labels " + (dir / "seg").string() + " --out " + (dir / "a").string(), &out), 0)
      << out;
  auto j = nlohmann::json::parse(ReadFileToString(dir / "a" / "run.json").value());
  EXPECT_EQ(j["results"]["label_source"].get<std::string>(), "topk");  // labels/ = top-k plane 0
  // labels/ merged into other ids than top-k plane 0 (as segment --indoor writes them): argmax.
  WriteTopkSegmentFolder(dir / "merged", frames);
  for (size_t i = 0; i < frames.size(); ++i) {
    const fs::path p = dir / "merged" / "labels" / (FrameName(static_cast<int>(i)) + ".png");
    ASSERT_TRUE(io::WriteLabelPng(p, LabelImage(frames[i].depth.width(), frames[i].depth.height(), 1, indoor::kFloor)).ok());
  }
  ASSERT_EQ(testing::RunCommand(base + " --labels " + (dir / "merged").string() + " --out " + (dir / "b").string(), &out),
            0)
      << out;
  j = nlohmann::json::parse(ReadFileToString(dir / "b" / "run.json").value());
  EXPECT_EQ(j["results"]["label_source"].get<std::string>(), "argmax");
  EXPECT_NE(j["results"]["warnings"].dump().find("--indoor"), std::string::npos);
  EXPECT_NE(j["results"]["warnings"].dump().find("no manifest"), std::string::npos);
}

TEST(FuseTsdfCli, TopkImageOfTheWrongSizeIsAnError) {
  const fs::path dir = testing::ScratchDir();
  const auto frames = WriteDataset(dir / "data", Scene());
  const int h = frames[0].depth.height();
  WriteTopkSegmentFolder(dir / "seg", frames, /*rows_override=*/3 * h - 1);
  std::string out;
  const int rc = testing::RunCommand(Tool() + " --dataset " + (dir / "data").string() + " --labels " +
                                         (dir / "seg").string() + " --quiet --out " + (dir / "out").string(),
                                     &out);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find((dir / "seg" / "topk" / (FrameName(0) + ".ids.png")).string()), std::string::npos) << out;
  EXPECT_NE(out.find(fmt::format("{}x{}", frames[0].depth.width(), 3 * h - 1)), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "out" / "mesh.ply"));
  // Probabilities whose size differs from the ids: the probability file is named.
  WriteTopkSegmentFolder(dir / "seg2", frames);
  LabelImage small(frames[0].depth.width(), 2 * h, 1, 0);
  ASSERT_TRUE(io::WriteLabelPng(dir / "seg2" / "topk" / (FrameName(3) + ".probs.png"), small).ok());
  EXPECT_EQ(testing::RunCommand(Tool() + " --dataset " + (dir / "data").string() + " --labels " +
                                    (dir / "seg2").string() + " --quiet --out " + (dir / "out2").string(),
                                &out),
            2)
      << out;
  EXPECT_NE(out.find((dir / "seg2" / "topk" / (FrameName(3) + ".probs.png")).string()), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "out2" / "mesh.ply"));
}

TEST(FuseTsdfCli, BadOptions) {
  const fs::path dir = testing::ScratchDir();
  WriteDataset(dir / "data", Scene());
  std::string out;
  EXPECT_EQ(
      testing::RunCommand(
          Tool() + " --dataset " + (dir / "data").string() + " --voxel_size_m -1 --out " + (dir / "o").string(), &out),
      2);
  EXPECT_NE(out.find("voxel_size_m"), std::string::npos) << out;
  EXPECT_EQ(
      testing::RunCommand(
          Tool() + " --dataset " + (dir / "data").string() + " --integrator nope --out " + (dir / "o").string(), &out),
      2);
  EXPECT_NE(out.find("nope"), std::string::npos) << out;
  EXPECT_EQ(
      testing::RunCommand(Tool() + " --dataset " + (dir / "nothing").string() + " --out " + (dir / "o").string(), &out),
      2);
  EXPECT_EQ(testing::RunCommand(Tool() + " --help", &out), 0);
  EXPECT_NE(out.find("--voxel_size_m"), std::string::npos);
}


// Voxel grid indices beyond the 21-bit keys would alias blocks and mesh edges: a 1 nm voxel, or a
// camera 21 km from the origin at 1 cm, is an error naming the voxel size option, not an empty
// map blamed on the depth scale.
TEST(FuseTsdfCli, GridIndicesBeyondTheKeyRangeAreAnError) {
  const fs::path dir = testing::ScratchDir();
  WriteDataset(dir / "data", Scene());
  std::string out;
  int rc = testing::RunCommand(Tool() + " --dataset " + (dir / "data").string() +
                                   " --voxel_size_m 1e-9 --quiet --out " + (dir / "out").string(),
                               &out);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("--voxel_size_m"), std::string::npos) << out;
  EXPECT_NE(out.find("21-bit key range"), std::string::npos) << out;
  EXPECT_EQ(out.find("depth scale"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "out" / "mesh.ply"));
  auto gt = io::ReadTrajectory(dir / "data" / "groundtruth.txt");
  ASSERT_TRUE(gt.ok());
  Trajectory far;
  for (size_t i = 0; i < gt->size(); ++i) {
    Rigid3d p = gt->pose(i);
    p.translation.x() += 21000.0;
    ASSERT_TRUE(far.Append(gt->stamp(i), p).ok());
  }
  ASSERT_TRUE(io::WriteTrajectory(dir / "far.txt", far).ok());
  rc = testing::RunCommand(Tool() + " --dataset " + (dir / "data").string() + " --trajectory " +
                               (dir / "far.txt").string() + " --voxel_size_m 0.01 --quiet --out " +
                               (dir / "out2").string(),
                           &out);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("camera at (20999"), std::string::npos) << out;
  EXPECT_NE(out.find("--voxel_size_m"), std::string::npos) << out;
  EXPECT_NE(out.find("21-bit key range"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "out2" / "mesh.ply"));
  // The same trajectory at 5 cm voxels is inside the range (+-52 km) and fuses.
  rc = testing::RunCommand(Tool() + " --dataset " + (dir / "data").string() + " --trajectory " +
                               (dir / "far.txt").string() + " --voxel_size_m 0.05 --quiet --out " +
                               (dir / "out3").string(),
                           &out);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_TRUE(fs::exists(dir / "out3" / "mesh.ply"));
}

// Median distance of a mesh's vertices to the analytic scene, in voxels of 4 cm.
double MedianSurfaceErrorVoxels(const Mesh& mesh, const Scene& scene) {
  std::vector<double> err;
  for (const auto& v : mesh.vertices) err.push_back(scene.SurfaceDistance(v.cast<double>()) / 0.04);
  std::sort(err.begin(), err.end());
  return err.empty() ? 1e9 : err[err.size() / 2];
}

// The odometry -> mesh path (issue 15, item 2): an estimate in its own frame (here the GT moved by
// a Sim(3), as a monocular or first-camera-anchored odometry would be) fused with the alignment
// file eval_ate writes (gt_from_est, io/transform_io.h) lands on the GT surface.
TEST(FuseTsdfCli, TransformFileBringsAnEstimateIntoTheGtFrame) {
  const fs::path dir = testing::ScratchDir();
  const Scene scene;
  WriteDataset(dir / "data", scene);
  auto gt = io::ReadTrajectory(dir / "data" / "groundtruth.txt");
  ASSERT_TRUE(gt.ok());
  const Sim3d gt_from_est(0.5, Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, -0.3, 1).normalized())),
                          Eigen::Vector3d(1.5, -2.0, 0.3));
  Trajectory est;
  for (size_t i = 0; i < gt->size(); ++i)
    ASSERT_TRUE(est.Append(gt->stamp(i), gt_from_est.Inverse().TransformPose(gt->pose(i))).ok());
  ASSERT_TRUE(io::WriteTrajectory(dir / "est.txt", est).ok());
  ASSERT_TRUE(io::WriteTransformFile(dir / "alignment.txt", gt_from_est, "gt_from_est, sim3").ok());
  const std::string common = " --dataset " + (dir / "data").string() + " --trajectory " + (dir / "est.txt").string() +
                             " --voxel_size_m 0.04 --truncation_m 0.12 --max_depth_m 6 --quiet";
  std::string out;
  int rc = testing::RunCommand(
      Tool() + common + " --transform " + (dir / "alignment.txt").string() + " --out " + (dir / "out").string(), &out);
  ASSERT_EQ(rc, 0) << out;
  auto mesh = io::ReadPly(dir / "out" / "mesh.ply");
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  EXPECT_LT(MedianSurfaceErrorVoxels(*mesh, scene), 0.05);
  auto run = ReadFileToString(dir / "out" / "run.json");
  ASSERT_TRUE(run.ok());
  EXPECT_EQ(nlohmann::json::parse(*run)["inputs"]["transform"].get<std::string>(), (dir / "alignment.txt").string());

  // Without the transform the estimate's frame (at half scale) does not fit the GT surface.
  rc = testing::RunCommand(Tool() + common + " --out " + (dir / "out_est").string(), &out);
  ASSERT_EQ(rc, 0) << out;
  auto in_est = io::ReadPly(dir / "out_est" / "mesh.ply");
  ASSERT_TRUE(in_est.ok());
  EXPECT_GT(MedianSurfaceErrorVoxels(*in_est, scene), 2.0);

  // --transform needs --trajectory; a bad matrix names the file.
  rc = testing::RunCommand(Tool() + " --dataset " + (dir / "data").string() + " --transform " +
                               (dir / "alignment.txt").string() + " --quiet --out " + (dir / "out2").string(),
                           &out);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("--transform"), std::string::npos) << out;
  ASSERT_TRUE(AtomicWriteString(dir / "bad.txt", "1 0 0 0\n0 1 0 0\n0 0 -1 0\n0 0 0 1\n").ok());
  rc = testing::RunCommand(
      Tool() + common + " --transform " + (dir / "bad.txt").string() + " --out " + (dir / "out3").string(), &out);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("bad.txt"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "out2"));
  EXPECT_FALSE(fs::exists(dir / "out3"));
}

// Re-meshing a saved map (issue 15, item 9): --from_map gives the mesh a fused run gives with the
// same mesher options, and other options without fusing again.
TEST(FuseTsdfCli, FromMapRemeshesASavedMapWithOtherOptions) {
  const fs::path dir = testing::ScratchDir();
  const Scene scene;
  const auto frames = WriteDataset(dir / "data", scene);
  WriteLabels(dir / "seg", frames);
  std::string out;
  int rc = testing::RunCommand(Tool() + " --dataset " + (dir / "data").string() + " --labels " +
                                   (dir / "seg").string() +
                                   " --voxel_size_m 0.04 --max_depth_m 6 --save_map --quiet --out " +
                                   (dir / "fused").string(),
                               &out);
  ASSERT_EQ(rc, 0) << out;
  auto fused = io::ReadPly(dir / "fused" / "mesh.ply");
  ASSERT_TRUE(fused.ok());

  rc = testing::RunCommand(Tool() + " --from_map " + (dir / "fused" / "map.tsdf").string() + " --quiet --out " +
                               (dir / "same").string(),
                           &out);
  ASSERT_EQ(rc, 0) << out;
  auto same = io::ReadPly(dir / "same" / "mesh.ply");
  ASSERT_TRUE(same.ok());
  EXPECT_EQ(same->vertices, fused->vertices);
  EXPECT_EQ(same->faces, fused->faces);
  EXPECT_EQ(same->labels, fused->labels);
  EXPECT_EQ(same->colors, fused->colors);

  rc = testing::RunCommand(Tool() + " --from_map " + (dir / "fused" / "map.tsdf").string() +
                               " --color_by semantic --min_weight 3 --quiet --out " + (dir / "remeshed").string(),
                           &out);
  ASSERT_EQ(rc, 0) << out;
  auto remeshed = io::ReadPly(dir / "remeshed" / "mesh.ply");
  ASSERT_TRUE(remeshed.ok());
  EXPECT_LT(remeshed->num_faces(), fused->num_faces());  // fewer cubes pass the higher weight
  EXPECT_GT(remeshed->num_faces(), 1000u);
  ASSERT_TRUE(remeshed->has_labels());
  for (size_t i = 0; i < remeshed->num_vertices(); ++i)
    EXPECT_EQ(remeshed->colors[i], IndoorLabelSet().Color(remeshed->labels[i])) << i;
  EXPECT_LT(MedianSurfaceErrorVoxels(*remeshed, scene), 0.05);

  // The saved map is all it reads: a dataset beside it is an error, as is a missing map.
  rc = testing::RunCommand(Tool() + " --from_map " + (dir / "fused" / "map.tsdf").string() + " --dataset " +
                               (dir / "data").string() + " --quiet --out " + (dir / "x").string(),
                           &out);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("--from_map"), std::string::npos) << out;
  rc = testing::RunCommand(Tool() + " --from_map " + (dir / "none.tsdf").string() + " --quiet --out " +
                               (dir / "y").string(),
                           &out);
  EXPECT_NE(rc, 0) << out;
  EXPECT_NE(out.find("none.tsdf"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "x"));
  EXPECT_FALSE(fs::exists(dir / "y"));
}

}  // namespace
}  // namespace semslam::mapping
