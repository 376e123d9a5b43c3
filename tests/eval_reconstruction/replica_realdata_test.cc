// Real data: the 4 replica_office0 depth frames, back-projected with their traj.txt poses, score
// against the (decimated) GT mesh with an accuracy of a few cm; a wrong pose scores clearly worse.
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "semslam/core/camera.h"
#include "semslam/eval/reconstruction_eval.h"
#include "semslam/io/image_io.h"
#include "semslam/io/ply.h"
#include "semslam/io/trajectory_io.h"
#include "test_paths.h"

namespace semslam {
namespace {

namespace fs = std::filesystem;

fs::path ReplicaDir() { return semslam::testing::SharedDataDir() / "replica_office0"; }

struct ReplicaInput {
  Camera camera;
  double depth_scale = 0;
  Trajectory poses;
};

ReplicaInput LoadReplica() {
  ReplicaInput in;
  std::ifstream f(ReplicaDir() / "cam_params.json");
  const nlohmann::json j = nlohmann::json::parse(f)["camera"];
  in.camera = Camera::Pinhole(j["w"], j["h"], j["fx"], j["fy"], j["cx"], j["cy"]);
  in.depth_scale = j["scale"];
  io::TrajectoryReadOptions o;
  o.format = io::TrajectoryFormat::kMatrixLines;
  auto t = io::ReadTrajectory(ReplicaDir() / "office0" / "traj.txt", o);
  EXPECT_TRUE(t.ok()) << t.status().ToString();
  if (t.ok()) in.poses = *t;
  return in;
}

// Every `stride`-th pixel of the 4 depth frames in the world frame; `perturb` is applied in the
// camera frame (world_from_cam * perturb), to simulate a wrong pose.
PointCloud BackProject(const ReplicaInput& in, int stride, const Rigid3d& perturb) {
  PointCloud cloud;
  for (int i = 0; i < 4; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "depth%06d.png", i);
    auto depth = io::ReadDepthPng(ReplicaDir() / "office0" / "results" / name, in.depth_scale);
    EXPECT_TRUE(depth.ok()) << depth.status().ToString();
    if (!depth.ok()) continue;
    EXPECT_EQ(depth->width(), in.camera.width);
    const Rigid3d world_from_cam = in.poses.pose(static_cast<size_t>(i)) * perturb;
    for (int y = 0; y < depth->height(); y += stride)
      for (int x = 0; x < depth->width(); x += stride) {
        const float z = depth->at(x, y);
        if (!(z > 0)) continue;
        const auto p = in.camera.Backproject(Eigen::Vector2d(x, y), z);
        if (p) cloud.vertices.push_back((world_from_cam * *p).cast<float>());
      }
  }
  return cloud;
}

TEST(ReplicaOffice0, BackProjectedDepthScoresAFewCentimetres) {
  SEMSLAM_REQUIRE_PATH(ReplicaDir() / "office0_mesh.ply");
  const ReplicaInput in = LoadReplica();
  ASSERT_GE(in.poses.size(), 4u);
  auto gt = io::ReadPly(ReplicaDir() / "office0_mesh.ply");
  ASSERT_TRUE(gt.ok()) << gt.status().ToString();
  ASSERT_EQ(gt->faces.size(), 50000u);

  const PointCloud good = BackProject(in, 2, Rigid3d::Identity());
  ASSERT_GT(good.vertices.size(), 500000u);
  eval::ReconstructionEvalOptions o;
  o.sampling.density_per_m2 = 2500;
  // The 4 views see only part of the office: score completeness on what they observed.
  eval::VoxelMask mask(0.05);
  ASSERT_TRUE(mask.AddPoints(good.vertices, 1).ok());
  o.observed_mask = mask;
  auto r = eval::EvaluateReconstruction(good, *gt, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  std::cout << "replica office0: " << good.vertices.size() << " back-projected points\n";
  std::cout << "replica office0, true poses: accuracy mean " << r->accuracy.mean << " median " << r->accuracy.median
            << ", completeness mean " << r->completeness.mean << " median " << r->completeness.median << ", F@5cm "
            << r->tanks_and_temples.fscore << " (" << r->rec_samples << " rec / " << r->gt_samples << " GT samples)\n";
  EXPECT_LT(r->accuracy.median, 0.03);
  EXPECT_LT(r->accuracy.mean, 0.05);
  EXPECT_GT(r->tanks_and_temples.precision, 0.8);

  // Wrong pose: 5 degrees about the camera's vertical axis and 10 cm sideways, every frame.
  const Rigid3d wrong(Eigen::Quaterniond(Eigen::AngleAxisd(5.0 * M_PI / 180.0, Eigen::Vector3d::UnitY())),
                      Eigen::Vector3d(0.10, 0, 0));
  const PointCloud bad = BackProject(in, 2, wrong);
  auto w = eval::EvaluateReconstruction(bad, *gt, o);
  ASSERT_TRUE(w.ok()) << w.status().ToString();
  std::cout << "replica office0, wrong poses: accuracy mean " << w->accuracy.mean << " median " << w->accuracy.median
            << ", F@5cm " << w->tanks_and_temples.fscore << "\n";
  EXPECT_GT(w->accuracy.median, 3 * r->accuracy.median);
  EXPECT_LT(w->tanks_and_temples.fscore, r->tanks_and_temples.fscore - 0.2);

  // ICP from the wrong poses recovers most of the accuracy (one rigid correction for all frames
  // is not exact: the perturbation is per camera).
  o.icp_enabled = true;
  o.icp.max_correspondence_distance_m = 0.3;
  auto icp = eval::EvaluateReconstruction(bad, *gt, o);
  ASSERT_TRUE(icp.ok()) << icp.status().ToString();
  std::cout << "replica office0, wrong poses + ICP: accuracy median " << icp->accuracy.median << "\n";
  EXPECT_LT(icp->accuracy.median, w->accuracy.median);
}

TEST(ReplicaOffice0, ToolOnBackProjectedCloud) {
  SEMSLAM_REQUIRE_PATH(ReplicaDir() / "office0_mesh.ply");
  const ReplicaInput in = LoadReplica();
  ASSERT_GE(in.poses.size(), 4u);
  const fs::path dir = semslam::testing::ScratchDir();
  ASSERT_TRUE(io::WritePly(dir / "rec.ply", BackProject(in, 4, Rigid3d::Identity())).ok());
  std::string out;
  const int rc = semslam::testing::RunCommand(
      (semslam::testing::BinDir() / "eval_completeness").string() + " --rec " + (dir / "rec.ply").string() + " --gt " +
          (ReplicaDir() / "office0_mesh.ply").string() + " --out " + (dir / "out").string() +
          " --density 2500 --quiet" + " --observed_dataset " + ReplicaDir().string(),
      &out);
  ASSERT_EQ(rc, 0) << out;
  std::ifstream f(dir / "out" / "metrics.json");
  const nlohmann::json m = nlohmann::json::parse(f);
  EXPECT_LT(m["accuracy"]["median"].get<double>(), 0.03);
  // Scored on the space the 4 frames observed, most of the GT there is reconstructed.
  EXPECT_LT(m["completeness"]["median"].get<double>(), 0.03);
  EXPECT_GT(m["tanks_and_temples"]["recall"].get<double>(), 0.8);
}

}  // namespace
}  // namespace semslam
