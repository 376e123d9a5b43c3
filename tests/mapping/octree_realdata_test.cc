// Real data: SemanticOctree's compatible mode against liboctomap's insertPointCloud on 7-Scenes
// RedKitchen frames (GT poses, fuse_tsdf's depth filter): every known cell has the same state.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include "octree_cells.h"
#include "semslam/datasets/frame_source.h"
#include "semslam/mapping/semantic_octree.h"
#include "test_paths.h"

namespace semslam::mapping {
namespace {

TEST(OctreeRealData, SevenScenesCompatibleModeEqualsOctomap) {
  const auto data = testing::SharedDataDir() / "7scenes_redkitchen";
  SEMSLAM_REQUIRE_PATH(data);
  auto source = datasets::OpenDataset(data);
  ASSERT_TRUE(source.ok()) << source.status().ToString();
  const auto& src = **source;
  ASSERT_TRUE(src.ground_truth().has_value());
  OctreeOptions o;
  o.resolution_m = 0.1;
  o.max_range_m = 3.0;
  o.mode = OctreeInsertMode::kCompatible;
  SemanticOptions semantic;
  SemanticOctree map(o, semantic);
  octomap::OcTree reference(o.resolution_m);
  size_t frames = 0;
  for (size_t i = 0; i < src.size() && frames < 3; i += 150) {
    auto f = src.Read(i);
    ASSERT_TRUE(f.ok()) << f.status().ToString();
    const auto pose = src.ground_truth()->FindExact(f->t_ns);
    ASSERT_TRUE(pose.has_value());
    FrameInput in;
    in.depth = &f->depth;
    in.camera = f->camera;
    in.world_from_cam = src.ground_truth()->pose(*pose);
    auto scan = map.PointsOf(in);
    ASSERT_TRUE(scan.ok()) << scan.status().ToString();
    map.InsertPoints(scan->points, scan->origin);
    octomap::Pointcloud cloud;
    for (const Eigen::Vector3f& p : scan->points) cloud.push_back(p.x(), p.y(), p.z());
    reference.insertPointCloud(cloud, octomap::point3d(scan->origin.x(), scan->origin.y(), scan->origin.z()),
                               o.max_range_m);
    ++frames;
  }
  map.Prune();
  const CellDifference d = Compare(KnownCells(map), KnownCells(reference));
  EXPECT_GT(d.known_a, 5000u);  // a room's worth of known cells (8,089 at 10 cm from these 3 frames)
  EXPECT_EQ(d.only_a, 0u);
  EXPECT_EQ(d.only_b, 0u);
  EXPECT_EQ(d.state_differs, 0u);
}

}  // namespace
}  // namespace semslam::mapping
