// End-to-end tests of the fuse_octree tool on the analytic scene written as a synth dataset
// (analytic_dataset.h), including the bad-input errors and the atomic --out.
#include <cmath>
#include <memory>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <octomap/ColorOcTree.h>

#include "analytic_dataset.h"
#include "analytic_scene.h"
#include "semslam/core/file_util.h"
#include "semslam/io/ply.h"
#include "semslam/mapping/semantic_octree.h"
#include "test_paths.h"

namespace semslam::mapping {
namespace {

std::string OctreeTool() { return (testing::BinDir() / "fuse_octree").string(); }

SemanticOptions OctreeCliSemantic() {
  SemanticOptions s;
  s.num_classes = static_cast<int>(IndoorLabelSet().size());
  return s;
}

TEST(FuseOctreeCli, AcceptanceInterfaceWritesTheTreesAndOccupiedVoxels) {
  const fs::path dir = testing::ScratchDir();
  const Scene scene;
  WriteDataset(dir / "data", scene);
  std::string out;
  const int rc = testing::RunCommand(OctreeTool() + " --dataset " + (dir / "data").string() +
                                         " --resolution_m 0.05 --quiet --out " + (dir / "out").string(),
                                     &out);
  ASSERT_EQ(rc, 0) << out;
  auto cloud = io::ReadPly(dir / "out" / "occupied.ply");
  ASSERT_TRUE(cloud.ok()) << cloud.status().ToString();
  ASSERT_GT(cloud->num_vertices(), 1000u);
  EXPECT_TRUE(cloud->has_colors());
  EXPECT_FALSE(cloud->has_labels());
  for (const auto& v : cloud->vertices) ASSERT_LE(scene.SurfaceDistance(v.cast<double>()), 0.5 * std::sqrt(3.0) * 0.05 + 1e-4);

  auto map = SemanticOctree::Load(dir / "out" / "map.ot", OctreeCliSemantic());
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  EXPECT_EQ(map->OccupiedVoxels().size(), cloud->num_vertices());
  std::unique_ptr<octomap::AbstractOcTree> read(octomap::AbstractOcTree::read((dir / "out" / "map_color.ot").string()));
  auto* color = dynamic_cast<octomap::ColorOcTree*>(read.get());
  ASSERT_NE(color, nullptr);
  EXPECT_DOUBLE_EQ(color->getResolution(), 0.05);
  size_t occupied = 0;
  for (auto it = color->begin_leafs(), end = color->end_leafs(); it != end; ++it) occupied += color->isNodeOccupied(*it);
  EXPECT_EQ(occupied, cloud->num_vertices());

  auto run = ReadFileToString(dir / "out" / "run.json");
  ASSERT_TRUE(run.ok());
  const auto j = nlohmann::json::parse(*run);
  EXPECT_EQ(j["tool"].get<std::string>(), "fuse_octree");
  EXPECT_EQ(j["results"]["frames_fused"].get<int>(), 6);
  EXPECT_EQ(j["results"]["occupied_voxels"].get<size_t>(), cloud->num_vertices());
  EXPECT_DOUBLE_EQ(j["options"]["resolution_m"].get<double>(), 0.05);
  EXPECT_TRUE(j["timings"].contains("integrate"));
}

TEST(FuseOctreeCli, LabelsTrajectoryAndMaxRange) {
  const fs::path dir = testing::ScratchDir();
  const Scene scene;
  const auto frames = WriteDataset(dir / "data", scene);
  WriteLabels(dir / "seg", frames);
  std::string out;
  const int rc = testing::RunCommand(OctreeTool() + " --dataset " + (dir / "data").string() + " --labels " +
                                         (dir / "seg").string() + " --trajectory " +
                                         (dir / "data" / "groundtruth.txt").string() +
                                         " --resolution_m 0.05 --max_range_m 2.0 --slice_z_m 0.2 0.4 --quiet --out " +
                                         (dir / "out").string(),
                                     &out);
  ASSERT_EQ(rc, 0) << out;
  auto cloud = io::ReadPly(dir / "out" / "occupied.ply");
  ASSERT_TRUE(cloud.ok()) << cloud.status().ToString();
  ASSERT_TRUE(cloud->has_labels());
  ASSERT_TRUE(cloud->has_confidences());
  size_t correct = 0;
  for (size_t i = 0; i < cloud->num_vertices(); ++i) {
    // Every occupied voxel is within max range of some camera.
    double nearest = 1e9;
    for (const auto& f : frames) nearest = std::min(nearest, (cloud->vertices[i].cast<double>() - f.world_from_cam.translation).norm());
    EXPECT_LE(nearest, 2.0 + 0.05);
    const uint16_t truth = scene.SurfaceLabel(cloud->vertices[i].cast<double>());
    correct += cloud->labels[i] == truth ? 1 : 0;
  }
  EXPECT_GE(static_cast<double>(correct), 0.95 * static_cast<double>(cloud->num_vertices()));
  EXPECT_TRUE(fs::exists(dir / "out" / "labels.csv"));
  auto yaml = ReadFileToString(dir / "out" / "slice.yaml");
  ASSERT_TRUE(yaml.ok());
  EXPECT_NE(yaml->find("image: slice.pgm"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "out" / "slice.pgm"));
}

TEST(FuseOctreeCli, BadInputsFailWithOneLineAndLeaveOutUntouched) {
  const fs::path dir = testing::ScratchDir();
  WriteDataset(dir / "data", Scene());
  const std::string data = " --dataset " + (dir / "data").string();
  std::string out;
  EXPECT_EQ(testing::RunCommand(OctreeTool() + data + " --resolution_m -1 --out " + (dir / "o").string(), &out), 2);
  EXPECT_NE(out.find("--resolution_m"), std::string::npos) << out;
  EXPECT_EQ(testing::RunCommand(OctreeTool() + data + " --slice_z_m 0.4 0.2 --out " + (dir / "o").string(), &out), 2);
  EXPECT_NE(out.find("--slice_z_m"), std::string::npos) << out;
  EXPECT_EQ(testing::RunCommand(OctreeTool() + data + " --mode nope --out " + (dir / "o").string(), &out), 2);
  EXPECT_NE(out.find("nope"), std::string::npos) << out;
  EXPECT_EQ(testing::RunCommand(OctreeTool() + " --dataset " + (dir / "nothing").string() + " --out " +
                                    (dir / "o").string(),
                                &out),
            2);
  EXPECT_NE(out.find("nothing"), std::string::npos) << out;
  // A depth scale that leaves no depth in range: an error naming the options, --out not created.
  EXPECT_EQ(testing::RunCommand(OctreeTool() + data + " --depth_units_per_metre 50 --out " + (dir / "o").string(), &out),
            2);
  EXPECT_NE(out.find("--depth_units_per_metre"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "o"));
  EXPECT_EQ(testing::RunCommand(OctreeTool() + " --help", &out), 0);
  EXPECT_NE(out.find("--max_range_m"), std::string::npos);
}

// --map queries on the analytic scene's map (labels fused): a point on the table top is occupied
// and a table, a ray from the first camera to the table hits it where the analytic intersection
// says (within a cell diagonal), the point half way is free, the table's solid inside is unknown
// (no ray crosses a solid), and malformed queries fail naming themselves.
TEST(FuseOctreeCli, QueriesAnswerFromAWrittenMap) {
  const fs::path dir = testing::ScratchDir();
  const Scene scene;
  const auto frames = WriteDataset(dir / "data", scene);
  WriteLabels(dir / "seg", frames);
  std::string out;
  ASSERT_EQ(testing::RunCommand(OctreeTool() + " --dataset " + (dir / "data").string() + " --labels " +
                                    (dir / "seg").string() + " --resolution_m 0.05 --quiet --out " + (dir / "m").string(),
                                &out),
            0)
      << out;
  const Eigen::Vector3d eye = ViewPoses()[0].translation, target(0.6, 0.0, 0.5);
  const Eigen::Vector3d dir_ray = target - eye;
  double t = 0;
  uint16_t label = 0;
  ASSERT_TRUE(scene.Intersect(eye, dir_ray, &t, &label));
  const Eigen::Vector3d mid = eye + 0.5 * t * dir_ray;
  const std::string q = OctreeTool() + " --map " + (dir / "m").string() + " --query_out " + (dir / "a.json").string() +
                        " --query 'point 0.6 0.0 0.49'" +
                        fmt::format(" --query 'ray {} {} {} {} {} {}'", eye.x(), eye.y(), eye.z(), dir_ray.x(),
                                    dir_ray.y(), dir_ray.z()) +
                        fmt::format(" --query 'point {} {} {}'", mid.x(), mid.y(), mid.z()) +
                        " --query 'box 0.45 -0.15 0.15 0.75 0.15 0.35'";
  ASSERT_EQ(testing::RunCommand(q, &out), 0) << out;
  auto text = ReadFileToString(dir / "a.json");
  ASSERT_TRUE(text.ok());
  const auto a = nlohmann::json::parse(*text);
  ASSERT_EQ(a.size(), 4u);
  EXPECT_EQ(a[0]["state"], "occupied");
  EXPECT_EQ(a[0]["class"], "table");
  ASSERT_TRUE(a[1]["hit"].get<bool>()) << a[1].dump();
  // The hit is a cell centre (half a diagonal from any point of it); the table top z = 0.5 lies on a
  // cell boundary, so the cells above it (z in [0.5, 0.55)) hold its points too, and the ray, at a
  // grazing angle g to the top, enters that layer 0.05 / sin(g) before the surface.
  const double sin_g = std::abs(dir_ray.z()) / dir_ray.norm();
  const double hit_m = a[1]["distance_m"].get<double>(), surface_m = t * dir_ray.norm();
  EXPECT_LE(hit_m, surface_m + 0.5 * std::sqrt(3.0) * 0.05);
  EXPECT_GE(hit_m, surface_m - 0.05 / sin_g - 0.5 * std::sqrt(3.0) * 0.05);
  EXPECT_EQ(a[1]["class"], "table");
  EXPECT_EQ(a[2]["state"], "free");
  EXPECT_EQ(a[3]["free"], 0);
  EXPECT_EQ(a[3]["occupied"], 0);
  EXPECT_GT(a[3]["unknown"].get<int>(), 0);
  EXPECT_NE(out.find("\"query\":\"point 0.6 0.0 0.49\""), std::string::npos) << out;  // one JSON line each on stdout

  EXPECT_EQ(testing::RunCommand(OctreeTool() + " --map " + (dir / "m").string() + " --query 'point 1 2'", &out), 2);
  EXPECT_NE(out.find("--query 1"), std::string::npos) << out;
  ASSERT_TRUE(AtomicWriteString(dir / "q.txt", "# queries\npoint 0 0 0\nray 0 0 1 0 0 0\n").ok());
  EXPECT_EQ(testing::RunCommand(OctreeTool() + " --map " + (dir / "m").string() + " --query_file " +
                                    (dir / "q.txt").string(),
                                &out),
            2);
  EXPECT_NE(out.find("q.txt:3"), std::string::npos) << out;  // the zero direction, named by file and line
  EXPECT_EQ(testing::RunCommand(OctreeTool() + " --query 'point 0 0 0'", &out), 2);
  EXPECT_NE(out.find("--map"), std::string::npos) << out;
}

}  // namespace
}  // namespace semslam::mapping
