// End-to-end tests of the eval_completeness tool: the acceptance interface and exit codes.
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mesh_fixtures.h"
#include "semslam/io/ply.h"
#include "test_paths.h"

namespace semslam {
namespace {

namespace fs = std::filesystem;
using semslam::testing::BinDir;
using semslam::testing::MakePlane;
using semslam::testing::RunCommand;
using semslam::testing::ScratchDir;

std::string Tool() { return (BinDir() / "eval_completeness").string(); }

nlohmann::json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

TEST(EvalCompletenessCli, WritesMetricsJsonWithAccuracyAndCompleteness) {
  const fs::path dir = ScratchDir();
  const double d = 0.02;
  ASSERT_TRUE(io::WritePly(dir / "gt.ply", MakePlane(5, 1.0, 0.0)).ok());
  ASSERT_TRUE(io::WritePly(dir / "rec.ply", MakePlane(3, 1.0, d)).ok());
  std::string out;
  const int rc = RunCommand(Tool() + " --rec " + (dir / "rec.ply").string() + " --gt " + (dir / "gt.ply").string() +
                                " --out " + (dir / "out").string() + " --quiet",
                            &out);
  ASSERT_EQ(rc, 0) << out;
  const nlohmann::json m = ReadJson(dir / "out" / "metrics.json");
  EXPECT_NEAR(m["accuracy"]["mean"].get<double>(), d, 1e-6);
  EXPECT_NEAR(m["accuracy"]["median"].get<double>(), d, 1e-6);
  EXPECT_NEAR(m["completeness"]["mean"].get<double>(), d, 1e-6);
  EXPECT_NEAR(m["completeness"]["median"].get<double>(), d, 1e-6);
  EXPECT_DOUBLE_EQ(m["completeness"]["fraction_within"]["0.05"].get<double>(), 1.0);
  EXPECT_TRUE(m.contains("tanks_and_temples") && m.contains("eth3d") && m.contains("dtu") &&
              m.contains("scannet_atlas"));
  EXPECT_FALSE(m.contains("semantic"));
  for (const char* f : {"run.json", "metrics.md", "metrics.csv", "rec_accuracy.ply", "gt_completeness.ply"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  const nlohmann::json run = ReadJson(dir / "out" / "run.json");
  EXPECT_EQ(run["tool"], "eval_completeness");
  EXPECT_NEAR(run["results"]["accuracy"]["mean"].get<double>(), d, 1e-6);
  // The coloured reconstruction has one coloured vertex per sample.
  auto vis = io::ReadPly(dir / "out" / "rec_accuracy.ply");
  ASSERT_TRUE(vis.ok());
  EXPECT_EQ(vis->vertices.size(), m["samples"]["rec"].get<size_t>());
  EXPECT_EQ(vis->colors.size(), vis->vertices.size());
}

// --viewer: view_scene's page beside the metrics, the mesh coloured by its error (every vertex of a
// plane 2 cm above the GT plane gets 2 cm). Skipped where the page bundle was not built (Node).
TEST(EvalCompletenessCli, ViewerPageBesideTheMetrics) {
  if (!fs::exists(BinDir() / "view_scene_web" / "viewer.js")) GTEST_SKIP() << "the view_scene bundle was not built";
  const fs::path dir = ScratchDir();
  ASSERT_TRUE(io::WritePly(dir / "gt.ply", MakePlane(5, 1.0, 0.0)).ok());
  ASSERT_TRUE(io::WritePly(dir / "rec.ply", MakePlane(3, 1.0, 0.02)).ok());
  std::string out;
  ASSERT_EQ(RunCommand(Tool() + " --rec " + (dir / "rec.ply").string() + " --gt " + (dir / "gt.ply").string() +
                           " --viewer --out " + (dir / "out").string() + " --quiet",
                       &out),
            0)
      << out;
  for (const char* f : {"index.html", "viewer.js", "scene.js", "run.json"})
    EXPECT_TRUE(fs::exists(dir / "out" / "viewer" / f)) << f;
  std::ifstream in(dir / "out" / "viewer" / "scene.js");
  const std::string scene((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(scene.find("\"errors\""), std::string::npos);
  EXPECT_EQ(ReadJson(dir / "out" / "run.json")["options"]["write_viewer"], true);
}

TEST(EvalCompletenessCli, SemanticRunWithTransformAndMapping) {
  const fs::path dir = ScratchDir();
  Mesh gt = MakePlane(4, 1.0, 0.0);
  gt.labels.assign(gt.vertices.size(), 0);
  for (size_t i = 0; i < gt.vertices.size(); ++i) gt.labels[i] = gt.vertices[i].x() < 0.5f ? 1 : 2;
  // rec: same plane 1 m higher (undone by --transform), labels in another id space (11, 12).
  Mesh rec = gt;
  for (auto& v : rec.vertices) v.z() += 1.f;
  for (auto& l : rec.labels) l = static_cast<uint16_t>(l + 10);
  ASSERT_TRUE(io::WritePly(dir / "gt.ply", gt).ok());
  ASSERT_TRUE(io::WritePly(dir / "rec.ply", rec).ok());
  std::ofstream(dir / "T.txt") << "1 0 0 0\n0 1 0 0\n0 0 1 -1\n0 0 0 1\n";
  std::ofstream(dir / "map.csv") << "src_id,dst_id\n11,1\n12,2\n";
  std::string out;
  const int rc =
      RunCommand(Tool() + " --rec " + (dir / "rec.ply").string() + " --gt " + (dir / "gt.ply").string() + " --out " +
                     (dir / "out").string() + " --transform " + (dir / "T.txt").string() + " --rec_label_map " +
                     (dir / "map.csv").string() + " --semantic on --quiet" + " --table_formats md,csv,json,tex",
                 &out);
  ASSERT_EQ(rc, 0) << out;
  const nlohmann::json m = ReadJson(dir / "out" / "metrics.json");
  EXPECT_LT(m["accuracy"]["max"].get<double>(), 1e-5);
  ASSERT_TRUE(m.contains("semantic"));
  // Vertex labels split at x = 0.5 within each triangle the same way on both sides: a copy.
  EXPECT_DOUBLE_EQ(m["semantic"]["miou"].get<double>(), 1.0);
  EXPECT_TRUE(fs::exists(dir / "out" / "semantic_errors.ply"));
  EXPECT_TRUE(fs::exists(dir / "out" / "metrics.tex"));
  EXPECT_TRUE(fs::exists(dir / "out" / "metrics_table.json"));
}

// Usage errors are reported by CLI11 ("--rec is required"), input errors by the tool.
void ExpectBadInput(const std::string& args, const fs::path& out_dir, const std::string& needle,
                    bool usage_error = false) {
  std::string out;
  const int rc = RunCommand(Tool() + " " + args + " --out " + out_dir.string(), &out);
  EXPECT_EQ(rc, 2) << out;
  if (!usage_error) {
    EXPECT_NE(out.find("eval_completeness: error:"), std::string::npos) << out;
  }
  EXPECT_NE(out.find(needle), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(out_dir / "metrics.json"));
}

TEST(EvalCompletenessCli, BadInputsExitWithCode2) {
  const fs::path dir = ScratchDir();
  const std::string gt = (dir / "gt.ply").string();
  ASSERT_TRUE(io::WritePly(gt, MakePlane(2, 1.0, 0.0)).ok());
  Mesh cloud = MakePlane(2, 1.0, 0.0);
  cloud.faces.clear();
  const std::string gt_cloud = (dir / "gt_cloud.ply").string();
  ASSERT_TRUE(io::WritePly(gt_cloud, cloud).ok());
  std::ofstream(dir / "empty.ply") << "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
                                      "property float z\nend_header\n";
  std::ofstream(dir / "garbage.ply") << "this is not a ply file\n";
  const std::string empty = (dir / "empty.ply").string(), garbage = (dir / "garbage.ply").string();

  ExpectBadInput("--rec " + empty + " --gt " + gt, dir / "o1", "empty.ply");
  ExpectBadInput("--rec " + garbage + " --gt " + gt, dir / "o2", "garbage.ply");
  ExpectBadInput("--rec " + (dir / "missing.ply").string() + " --gt " + gt, dir / "o3", "missing.ply");
  ExpectBadInput("--rec " + gt + " --gt " + gt_cloud + " --gt_mode mesh", dir / "o4", "no faces");
  ExpectBadInput("--rec " + gt + " --gt " + gt + " --semantic on", dir / "o5", "label");
  ExpectBadInput("--rec " + gt + " --gt " + gt + " --density -3", dir / "o6", "density");
  ExpectBadInput("--gt " + gt, dir / "o7", "--rec", /*usage_error=*/true);
  // A GT cloud is fine without --gt_mode mesh (nearest-neighbour distances).
  std::string out;
  EXPECT_EQ(RunCommand(Tool() + " --rec " + gt + " --gt " + gt_cloud + " --quiet --out " + (dir / "o8").string(), &out),
            0)
      << out;
}


// Numbers user input can push out of range: a sample count from a huge area, voxel grid indices
// beyond the 21-bit keys, distances beyond the float range. Each is an error naming the input and
// the option, with no metrics.json.
TEST(EvalCompletenessCli, OutOfRangeNumbersAreErrorsNamingTheOption) {
  const fs::path dir = ScratchDir();
  const std::string gt = (dir / "gt.ply").string();
  ASSERT_TRUE(io::WritePly(gt, MakePlane(2, 1.0, 0.0)).ok());
  // A mesh whose vertices sit at 3e38: its area times the density overflows any sample count.
  Mesh huge = MakePlane(2, 1.0, 0.0);
  for (auto& v : huge.vertices) v *= 3e38f;
  const std::string huge_mesh = (dir / "huge_mesh.ply").string();
  ASSERT_TRUE(io::WritePly(huge_mesh, huge).ok());
  ExpectBadInput("--rec " + huge_mesh + " --gt " + gt, dir / "o1", "--density_per_m2");
  ExpectBadInput("--rec " + huge_mesh + " --gt " + gt, dir / "o1", "huge_mesh.ply");
  ExpectBadInput("--rec " + gt + " --gt " + huge_mesh, dir / "o2", "the ground truth");
  // A cloud at metre scale downsampled at 1 nm: 10^9 voxels per metre, beyond +-2^20.
  Mesh cloud = MakePlane(4, 1.0, 0.5);
  cloud.faces.clear();
  const std::string rec_cloud = (dir / "rec_cloud.ply").string();
  ASSERT_TRUE(io::WritePly(rec_cloud, cloud).ok());
  ExpectBadInput("--rec " + rec_cloud + " --gt " + gt + " --voxel_size_m 1e-9", dir / "o3", "--voxel_size_m");
  ExpectBadInput("--rec " + rec_cloud + " --gt " + gt + " --voxel_size_m 1e-9", dir / "o3", "21-bit key range");
  ExpectBadInput("--rec " + rec_cloud + " --gt " + gt + " --atlas_voxel_m 1e-9", dir / "o4", "--atlas_voxel_m");
  // Points 21 km apart at 1 cm voxels alias as well.
  Mesh far = cloud;
  far.vertices.push_back(Eigen::Vector3f(21000.f, 0.f, 0.f));
  const std::string far_cloud = (dir / "far_cloud.ply").string();
  ASSERT_TRUE(io::WritePly(far_cloud, far).ok());
  ExpectBadInput("--rec " + far_cloud + " --gt " + gt + " --voxel_size_m 0.01", dir / "o5", "21000");
  // The observed-voxel mask at 1 nm.
  ExpectBadInput("--rec " + gt + " --gt " + gt + " --observed_voxels " + rec_cloud + " --observed_voxel_size_m 1e-9",
                 dir / "o6", "--observed_voxel_size_m");
  ExpectBadInput("--rec " + gt + " --gt " + gt + " --observed_voxels " + rec_cloud + " --observed_dilation 1000",
                 dir / "o7", "--observed_dilation");
  // A Sim(3) transform that scales finite points past the float range.
  std::ofstream(dir / "scale.txt") << "1e39 0 0 0\n0 1e39 0 0\n0 0 1e39 0\n0 0 0 1\n";
  ExpectBadInput("--rec " + rec_cloud + " --gt " + gt + " --transform " + (dir / "scale.txt").string(), dir / "o8",
                 "float range");
  // The same inputs at sane settings still evaluate.
  std::string out;
  EXPECT_EQ(RunCommand(Tool() + " --rec " + far_cloud + " --gt " + gt + " --voxel_size_m 0.1 --atlas_voxel_m 0.1 --quiet --out " +
                           (dir / "ok").string(),
                       &out),
            0)
      << out;
}

}  // namespace
}  // namespace semslam
