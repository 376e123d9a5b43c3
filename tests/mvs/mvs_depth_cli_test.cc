// End-to-end tests of the mvs_depth tool on a small synthetic terrain survey written here by the
// generator (synth layout, 160x120), including the bad-input errors.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <tuple>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "semslam/datasets/frame_source.h"
#include "semslam/io/colmap_model.h"
#include "semslam/io/image_io.h"
#include "semslam/io/ply.h"
#include "semslam/io/trajectory_io.h"
#include "semslam/mvs/colmap_workspace.h"
#include "semslam/synth/synth.h"
#include "test_paths.h"

namespace semslam::mvs {
namespace {
namespace fs = std::filesystem;

// The generator's survey_nadir at 160x120 over bare textured terrain: 9 frames at 1 Hz over 300 m
// by default; GeoTerrainDataset below is the geo-referenced variant.
fs::path TerrainDataset(const fs::path& dir, int frames = 9, double rate_hz = 1.0, double size_m = 300.0,
                        bool geo = false) {
  synth::SynthOptions o;
  o.out_dir = dir;
  o.scene = synth::SceneKind::kTerrain;
  o.trajectory = "survey_nadir";
  o.width = 160;
  o.height = 120;
  o.frames = frames;
  o.camera_rate_hz = rate_hz;
  o.terrain.size_m = size_m;
  o.terrain.buildings = 0;
  o.terrain.trees = 0;
  o.terrain.texture_scale_m = 0.5;
  o.geo_reference = geo;
  o.progress = SilentProgress();
  auto s = synth::RunSynth(o);
  EXPECT_TRUE(s.ok()) << s.status().ToString();
  return dir;
}

std::string Tool() { return (testing::BinDir() / "mvs_depth").string(); }
const char* kFastFlags = " --min_depth_m 20 --max_depth_m 150 --keyframe_baseline_ratio 0.18 --max_views 4 "
                         "--iterations 3 --threads 2 --quiet";

nlohmann::json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

TEST(MvsDepthCli, WritesDepthNormalsRunJsonAndMetricsForASyntheticSurvey) {
  const fs::path dir = testing::ScratchDir();
  const fs::path data = TerrainDataset(dir / "data");
  const fs::path out = dir / "out";
  std::string log;
  ASSERT_EQ(testing::RunCommand(Tool() + " --dataset " + data.string() + " --out " + out.string() + kFastFlags, &log),
            0)
      << log;
  const nlohmann::json run = ReadJson(out / "run.json");
  EXPECT_EQ(run["tool"], "mvs_depth");
  const nlohmann::json& keys = run["results"]["keyframes"];
  ASSERT_GE(keys.size(), 2u);
  EXPECT_TRUE(run["timings"]["patch_match_ms_per_keyframe"].is_object());
  EXPECT_EQ(run["timings"]["patch_match_ms_per_keyframe"].size(), keys.size());
  EXPECT_EQ(keys[0]["domain"], "global");
  EXPECT_EQ(keys[1]["domain"], "plane");  // the dynamic domain from the previous keyframe's depth
  for (const auto& k : keys) {
    const std::string name = k["frame"];
    auto depth = io::ReadFloatPfm(out / "depth" / (name + ".pfm"));
    ASSERT_TRUE(depth.ok()) << depth.status().ToString();
    EXPECT_EQ(depth->width(), 160);
    EXPECT_EQ(depth->height(), 120);
    auto normal = io::ReadFloatPfm(out / "normal" / (name + ".pfm"));
    ASSERT_TRUE(normal.ok());
    EXPECT_EQ(normal->channels(), 3);
    for (double r : k["source_baseline_ratios"]) {
      EXPECT_GE(r, 0.04);
      EXPECT_LE(r, 0.6);
    }
  }
  const nlohmann::json& m = run["results"]["depth_metrics"];
  ASSERT_TRUE(m.is_object());
  // End to end with 3 iterations and the first keyframe on the global range (89.6 % within 1 %,
  // density 77.6 % after the consistency filter here: the first and last keyframes' trailing /
  // leading strips are seen by no other keyframe); the >= 85 % bar of one keyframe on the dynamic
  // domain is PatchMatch.RecoversTerrainDepth...'s.
  EXPECT_GE(m["within_1pct"].get<double>(), 0.85);
  EXPECT_LE(m["outlier_rate"].get<double>(), 0.02);
  EXPECT_GE(m["density"].get<double>(), 0.7);
  EXPECT_TRUE(fs::exists(out / "depth_metrics.csv"));
  EXPECT_TRUE(fs::exists(out / "depth_metrics.md"));
  // The options block is a valid --config for the same tool.
  EXPECT_EQ(run["options"]["min_depth_m"].get<double>(), 20.0);
  EXPECT_TRUE(run["options"]["dynamic_domain"].get<bool>());
  // fused.ply: binary PLY with normals and colour, as many points as run.json says; they lie on the
  // generator's terrain mesh (eval_completeness, exact point-to-triangle distances): a fused point is
  // the mean of >= 3 depth estimates, each within 1 % of the true depth for >= 85 % of pixels, so at
  // 60 m the median distance stays under 1 % of the depth (0.6 m) and most points within it.
  auto cloud = io::ReadPly(out / "fused.ply");
  ASSERT_TRUE(cloud.ok()) << cloud.status().ToString();
  EXPECT_EQ(cloud->num_vertices(), run["results"]["fused_points"].get<size_t>());
  EXPECT_GT(cloud->num_vertices(), 1000u);
  EXPECT_TRUE(cloud->has_normals());
  EXPECT_TRUE(cloud->has_colors());
  ASSERT_EQ(testing::RunCommand(testing::ToolPath("eval_completeness") + " --rec " + (out / "fused.ply").string() +
                                    " --gt " + (data / "scene_mesh.ply").string() + " --out " +
                                    (dir / "eval").string() + " --density_per_m2 1 --quiet",
                                &log),
            0)
      << log;
  const nlohmann::json acc = ReadJson(dir / "eval" / "metrics.json")["accuracy"];
  EXPECT_LT(acc["median"].get<double>(), 0.6) << acc.dump();
  // COLMAP's dense layout beside it.
  for (const auto& k : keys) {
    const std::string name = k["frame"];
    const fs::path depth = out / "stereo" / "depth_maps" / (name + ".png.geometric.bin");
    auto g = io::ReadColmapDenseArray(depth);
    ASSERT_TRUE(g.ok()) << g.status().ToString();
    auto pfm = io::ReadFloatPfm(out / "depth" / (name + ".pfm"));
    ASSERT_TRUE(pfm.ok());
    EXPECT_TRUE(std::equal(g->data(), g->data() + g->num_pixels(), pfm->data()));
    EXPECT_TRUE(fs::exists(out / "stereo" / "normal_maps" / (name + ".png.geometric.bin")));
    EXPECT_TRUE(fs::exists(out / "images" / (name + ".png")));
  }
  EXPECT_TRUE(fs::exists(out / "stereo" / "fusion.cfg"));
  auto model = io::ReadColmapModel(out / "sparse");
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  EXPECT_EQ(model->images.size(), keys.size());
  EXPECT_GT(model->points3d.size(), 100u);
}

// The maps as a dataset (issue 17 item 5: "into a mesh by handing the depth maps to fuse_tsdf as a
// dataset"): OUT/posed_rgbd is read by the dataset layer with the keyframes' poses and their PFM
// depth in metres (60 m here, beyond what 16-bit millimetres hold), and fuse_tsdf meshes it; the
// mesh lies on the generator's terrain (median distance under 1 % of the 60 m depth, as fused.ply's).
TEST(MvsDepthCli, PosedRgbdOutputIsADatasetThatFuseTsdfMeshesOntoTheTerrain) {
  const fs::path dir = testing::ScratchDir();
  const fs::path data = TerrainDataset(dir / "data");
  const fs::path out = dir / "out";
  std::string log;
  ASSERT_EQ(testing::RunCommand(Tool() + " --dataset " + data.string() + " --out " + out.string() + kFastFlags +
                                    " --no_colmap_layout --no_fuse",
                                &log),
            0)
      << log;
  const nlohmann::json keys = ReadJson(out / "run.json")["results"]["keyframes"];
  ASSERT_GE(keys.size(), 2u);
  auto posed = datasets::OpenDataset(out / "posed_rgbd");
  ASSERT_TRUE(posed.ok()) << posed.status().ToString();
  EXPECT_EQ((*posed)->layout(), "posed_rgbd");
  ASSERT_EQ((*posed)->size(), keys.size());
  auto synth = datasets::OpenDataset(data);
  ASSERT_TRUE(synth.ok());
  datasets::ReadOptions ro;
  ro.imu = false;
  for (size_t k = 0; k < keys.size(); ++k) {
    auto f = (*posed)->Read(k, ro);
    ASSERT_TRUE(f.ok()) << f.status().ToString();
    EXPECT_EQ(f->name, keys[k]["frame"].get<std::string>());
    auto pfm = io::ReadFloatPfm(out / "depth" / (f->name + ".pfm"));
    ASSERT_TRUE(pfm.ok());
    EXPECT_TRUE(std::equal(pfm->data(), pfm->data() + pfm->num_pixels(), f->depth.data())) << f->name;
    // Its pose is the synth frame's ground truth (mvs_depth's input poses).
    size_t index = 0;
    while (index < (*synth)->size() && (*synth)->frame_name(index) != f->name) ++index;
    ASSERT_LT(index, (*synth)->size()) << f->name;
    auto g = (*synth)->Read(index, ro);
    ASSERT_TRUE(g.ok() && g->gt_world_from_cam && f->gt_world_from_cam);
    EXPECT_LT(TranslationDistance(*g->gt_world_from_cam, *f->gt_world_from_cam), 1e-9) << f->name;
    EXPECT_LT(RotationDistanceRad(*g->gt_world_from_cam, *f->gt_world_from_cam), 1e-9) << f->name;
    EXPECT_EQ(f->camera.fx, (*synth)->camera().fx);
  }
  ASSERT_EQ(testing::RunCommand(testing::ToolPath("fuse_tsdf") + " --dataset " + (out / "posed_rgbd").string() +
                                    " --voxel_size_m 1 --truncation_m 4 --max_depth_m 200 --quiet --out " +
                                    (dir / "mesh").string(),
                                &log),
            0)
      << log;
  ASSERT_EQ(testing::RunCommand(testing::ToolPath("eval_completeness") + " --rec " + (dir / "mesh" / "mesh.ply").string() +
                                    " --gt " + (data / "scene_mesh.ply").string() + " --out " +
                                    (dir / "eval").string() + " --density_per_m2 1 --quiet",
                                &log),
            0)
      << log;
  const nlohmann::json acc = ReadJson(dir / "eval" / "metrics.json")["accuracy"];
  EXPECT_GT(acc["count"].get<double>(), 1000) << acc.dump();
  EXPECT_LT(acc["median"].get<double>(), 0.6) << acc.dump();
}

// dataset convert --to colmap, then mvs_depth --workspace on it (text model, then the same model
// in binary): the same images, camera and poses, so the same keyframes and depth maps as --dataset.
// The poses pass through cam_from_world in text (17 digits) and back, so they differ in the last
// bits, and PatchMatch's propagation and random search, seeded alike, diverge on a few pixels: the
// maps agree within 1 % on at least 98 % of the pixels (measured 98.6-99.4 %).
TEST(MvsDepthCli, ColmapWorkspaceFromDatasetConvertGivesTheDatasetsDepth) {
  const fs::path dir = testing::ScratchDir();
  const fs::path data = TerrainDataset(dir / "data");
  const fs::path ws = dir / "ws";
  std::string log;
  ASSERT_EQ(testing::RunCommand(testing::ToolPath("dataset") + " convert " + data.string() + " " + ws.string() +
                                    " --to colmap --max_frames 5 --quiet",
                                &log),
            0)
      << log;
  auto model = io::ReadColmapModel(ws / "sparse");
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  ASSERT_EQ(model->images.size(), 5u);
  EXPECT_TRUE(model->points3d.empty());
  EXPECT_EQ(model->cameras.at(1).model, "PINHOLE");
  const std::string flags = std::string(kFastFlags) + " --no_eval --max_frames 5";
  ASSERT_EQ(testing::RunCommand(Tool() + " --dataset " + data.string() + " --out " + (dir / "a").string() + flags,
                                &log),
            0)
      << log;
  ASSERT_EQ(testing::RunCommand(Tool() + " --workspace " + ws.string() + " --out " + (dir / "b").string() + flags,
                                &log),
            0)
      << log;
  const nlohmann::json a = ReadJson(dir / "a" / "run.json"), b = ReadJson(dir / "b" / "run.json");
  ASSERT_EQ(a["results"]["keyframes"].size(), b["results"]["keyframes"].size());
  for (size_t k = 0; k < a["results"]["keyframes"].size(); ++k) {
    const std::string name = a["results"]["keyframes"][k]["frame"];
    EXPECT_EQ(b["results"]["keyframes"][k]["frame"], name);  // the image name's stem
    auto da = io::ReadFloatPfm(dir / "a" / "depth" / (name + ".pfm"));
    auto db = io::ReadFloatPfm(dir / "b" / "depth" / (name + ".pfm"));
    ASSERT_TRUE(da.ok() && db.ok()) << name;
    size_t same = 0, valid = 0;
    for (size_t i = 0; i < da->num_pixels(); ++i) {
      valid += da->data()[i] > 0;
      same += da->data()[i] > 0 && std::abs(da->data()[i] - db->data()[i]) <= 0.01f * da->data()[i];
    }
    EXPECT_GE(same, valid * 98 / 100) << name;
  }
  const double fused_a = a["results"]["fused_points"], fused_b = b["results"]["fused_points"];
  EXPECT_NEAR(fused_b, fused_a, 0.05 * fused_a);
  // The same model in binary, with points3D (every 10th point of fused.ply): the sparse points
  // bound the first keyframe's search domain (a plane fitted to those it sees).
  auto fused = io::ReadPly(dir / "a" / "fused.ply");
  ASSERT_TRUE(fused.ok());
  for (size_t i = 0; i < fused->num_vertices(); i += 10) {
    io::ColmapPoint3D pt;
    pt.point3d_id = i + 1;
    pt.xyz = fused->vertices[i].cast<double>();
    model->points3d[pt.point3d_id] = pt;
  }
  fs::remove(ws / "sparse" / "cameras.txt");
  fs::remove(ws / "sparse" / "images.txt");
  fs::remove(ws / "sparse" / "points3D.txt");
  ASSERT_TRUE(io::WriteColmapModel(ws / "sparse", *model, /*binary=*/true).ok());
  ASSERT_EQ(testing::RunCommand(Tool() + " --workspace " + ws.string() + " --out " + (dir / "c").string() +
                                    " --min_depth_m 20 --max_depth_m 150 --max_views 4 --threads 2 --quiet --no_eval "
                                    "--max_frames 2 --iterations 1 --no_colmap_layout --no_fuse",
                                &log),
            0)
      << log;
  const nlohmann::json c = ReadJson(dir / "c" / "run.json");
  EXPECT_EQ(c["results"]["keyframes"][0]["frame"], a["results"]["keyframes"][0]["frame"]);
  EXPECT_EQ(c["results"]["keyframes"][0]["sources"], nlohmann::json::array({"2.000000"}));
  EXPECT_TRUE(fs::exists(dir / "c" / "depth" / "1.000000.pfm"));
  EXPECT_EQ(c["results"]["sparse_points"].get<size_t>(), model->points3d.size());
  EXPECT_EQ(c["results"]["keyframes"][0]["domain"], "sparse_plane");
  EXPECT_FALSE(fs::exists(dir / "c" / "stereo"));
  EXPECT_FALSE(fs::exists(dir / "c" / "fused.ply"));
  // A camera model that is not undistorted here (fisheye) is refused with the fix in the message.
  model->cameras.at(1).model = "OPENCV_FISHEYE";
  model->cameras.at(1).params.resize(8, 0.0);
  ASSERT_TRUE(io::WriteColmapModel(ws / "sparse", *model, /*binary=*/true).ok());
  EXPECT_EQ(testing::RunCommand(Tool() + " --workspace " + ws.string() + " --out " + (dir / "d").string() + flags,
                                &log),
            2);
  EXPECT_NE(log.find("image_undistorter"), std::string::npos) << log;
  EXPECT_NE(log.find("cameras.bin"), std::string::npos) << log;
  // Both inputs or none.
  EXPECT_EQ(testing::RunCommand(Tool() + " --out " + (dir / "e").string() + " --quiet", &log), 2);
  EXPECT_NE(log.find("--workspace"), std::string::npos) << log;
}

// `image` as a camera with radtan distortion `cam` would have seen it: each distorted pixel takes
// the colour at its undistorted position (core Camera::Undistort, bilinear); black outside.
ColorImage MvsCliDistort(const ColorImage& image, const Camera& cam) {
  ColorImage out(image.width(), image.height(), image.channels(), 0);
  for (int v = 0; v < image.height(); ++v)
    for (int u = 0; u < image.width(); ++u) {
      const auto xy = cam.Undistort(Eigen::Vector2d((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy));
      if (!xy) continue;
      const double x = cam.fx * xy->x() + cam.cx, y = cam.fy * xy->y() + cam.cy;
      const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
      if (x0 < 0 || y0 < 0 || x0 + 1 >= image.width() || y0 + 1 >= image.height()) continue;
      const double ax = x - x0, ay = y - y0;
      for (int c = 0; c < image.channels(); ++c) {
        const auto at = [&](int xx, int yy) { return static_cast<double>(image.at(xx, yy, c)); };
        const double val = (1 - ay) * ((1 - ax) * at(x0, y0) + ax * at(x0 + 1, y0)) +
                           ay * ((1 - ax) * at(x0, y0 + 1) + ax * at(x0 + 1, y0 + 1));
        out.at(u, v, c) = static_cast<uint8_t>(std::lround(val));
      }
    }
  return out;
}

// A COLMAP workspace whose camera is OPENCV (k1 k2 p1 p2): its images distorted here from the
// pinhole workspace's exact renders with known coefficients. mvs_depth undistorts them through the
// model into the same pinhole camera, so its depth is as accurate against the generator's exact
// depth as the pinhole workspace's.
TEST(MvsDepthCli, DistortedColmapCameraIsUndistortedThroughItsModel) {
  const fs::path dir = testing::ScratchDir();
  const fs::path data = TerrainDataset(dir / "data");
  const fs::path ws = dir / "ws", wsd = dir / "ws_distorted";
  std::string log;
  ASSERT_EQ(testing::RunCommand(testing::ToolPath("dataset") + " convert " + data.string() + " " + ws.string() +
                                    " --to colmap --max_frames 5 --quiet",
                                &log),
            0)
      << log;
  fs::copy(ws, wsd, fs::copy_options::recursive);
  auto model = io::ReadColmapModel(wsd / "sparse");
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  io::ColmapCamera& cc = model->cameras.at(1);
  Camera cam = Camera::Pinhole(static_cast<int>(cc.width), static_cast<int>(cc.height), cc.params[0], cc.params[1],
                               cc.params[2] - 0.5, cc.params[3] - 0.5);
  cam.model = CameraModel::kRadTan;
  cam.distortion = {-0.12, 0.03, 0.002, -0.001, 0.0};
  cc.model = "OPENCV";
  cc.params = {cc.params[0], cc.params[1], cc.params[2], cc.params[3], -0.12, 0.03, 0.002, -0.001};
  ASSERT_TRUE(io::WriteColmapModel(wsd / "sparse", *model, /*binary=*/false).ok());
  double moved = 0;  // how far the distortion moves the image corner (px)
  {
    const Eigen::Vector2d corner(-cam.cx / cam.fx, -cam.cy / cam.fy);
    moved = ((cam.Distort(corner) - corner).array() * Eigen::Array2d(cam.fx, cam.fy)).matrix().norm();
  }
  EXPECT_GT(moved, 3.0);
  for (const auto& [id, im] : model->images) {
    auto c = io::ReadColorImage(wsd / "images" / im.name);
    ASSERT_TRUE(c.ok());
    ASSERT_TRUE(io::WriteColorImage(wsd / "images" / im.name, MvsCliDistort(*c, cam)).ok());
  }
  const std::string flags = std::string(kFastFlags) + " --no_colmap_layout --no_fuse";
  ASSERT_EQ(
      testing::RunCommand(Tool() + " --workspace " + ws.string() + " --out " + (dir / "a").string() + flags, &log), 0)
      << log;
  ASSERT_EQ(
      testing::RunCommand(Tool() + " --workspace " + wsd.string() + " --out " + (dir / "b").string() + flags, &log), 0)
      << log;
  const nlohmann::json a = ReadJson(dir / "a" / "run.json"), b = ReadJson(dir / "b" / "run.json");
  EXPECT_NE(b["inputs"]["layout"].get<std::string>().find("OPENCV camera undistorted"), std::string::npos);
  ASSERT_EQ(a["results"]["keyframes"].size(), b["results"]["keyframes"].size());
  size_t valid_a = 0, valid_b = 0, true_a = 0, true_b = 0;
  for (const auto& k : a["results"]["keyframes"]) {
    const std::string name = k["frame"];
    auto da = io::ReadFloatPfm(dir / "a" / "depth" / (name + ".pfm"));
    auto db = io::ReadFloatPfm(dir / "b" / "depth" / (name + ".pfm"));
    auto truth = io::ReadFloatPfm(data / "depth_exact" / (name + ".pfm"));
    ASSERT_TRUE(da.ok() && db.ok() && truth.ok()) << name;
    for (size_t i = 0; i < da->num_pixels(); ++i) {
      const float g = truth->data()[i], ea = da->data()[i], eb = db->data()[i];
      valid_a += ea > 0;
      valid_b += eb > 0;
      true_a += ea > 0 && std::abs(ea - g) <= 0.01f * g;
      true_b += eb > 0 && std::abs(eb - g) <= 0.01f * g;
    }
  }
  // Measured: pinhole 44911 pixels, 87.2 % within 1 % of the truth; distorted 43041, 85.8 % (the
  // test's distortion and the tool's undistortion each resample bilinearly); the same distorted
  // images read as PINHOLE (no undistortion): 36546 pixels, 12.3 % within 1 %.
  EXPECT_GE(valid_b, valid_a * 85 / 100);  // the corners the distortion pushes out are lost
  EXPECT_GE(true_b, valid_b * 83 / 100);
  EXPECT_GE(true_b, true_a * 90 / 100);
}

// A dataset whose camera has radtan distortion (the generator renders through it): dataset convert
// --to colmap writes it as COLMAP's OPENCV camera, and mvs_depth --workspace undistorts through it:
// fused.ply lies on the generator's terrain mesh as the pinhole survey's does (the first test).
// Measured: 5931 points, median 0.223 m from the mesh; the same workspace read as PINHOLE (no
// undistortion, by hand): 3779 points, median 1.19 m.
TEST(MvsDepthCli, RadtanDatasetConvertsToAnOpencvWorkspaceThatMvsDepthUndistorts) {
  const fs::path dir = testing::ScratchDir();
  synth::SynthOptions o;
  o.out_dir = dir / "data";
  o.scene = synth::SceneKind::kTerrain;
  o.trajectory = "survey_nadir";
  o.width = 160;
  o.height = 120;
  o.frames = 5;
  o.camera_rate_hz = 1.0;
  o.terrain.size_m = 300.0;
  o.terrain.buildings = 0;
  o.terrain.trees = 0;
  o.terrain.texture_scale_m = 0.5;
  o.distortion_model = "radtan";
  o.distortion = {-0.12, 0.03, 0.002, -0.001};
  o.progress = SilentProgress();
  auto synth = synth::RunSynth(o);
  ASSERT_TRUE(synth.ok()) << synth.status().ToString();
  const fs::path ws = dir / "ws";
  std::string log;
  ASSERT_EQ(testing::RunCommand(testing::ToolPath("dataset") + " convert " + o.out_dir.string() + " " + ws.string() +
                                    " --to colmap --quiet",
                                &log),
            0)
      << log;
  auto model = io::ReadColmapModel(ws / "sparse");
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  const io::ColmapCamera& cc = model->cameras.at(1);
  EXPECT_EQ(cc.model, "OPENCV");
  ASSERT_EQ(cc.params.size(), 8u);
  for (size_t i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(cc.params[4 + i], o.distortion[i]) << i;
  ASSERT_EQ(testing::RunCommand(Tool() + " --workspace " + ws.string() + " --out " + (dir / "out").string() +
                                    kFastFlags + " --no_colmap_layout",
                                &log),
            0)
      << log;
  const nlohmann::json run = ReadJson(dir / "out" / "run.json");
  EXPECT_NE(run["inputs"]["layout"].get<std::string>().find("OPENCV camera undistorted"), std::string::npos);
  ASSERT_GT(run["results"]["fused_points"].get<size_t>(), 1000u);
  ASSERT_EQ(
      testing::RunCommand(testing::ToolPath("eval_completeness") + " --rec " + (dir / "out" / "fused.ply").string() +
                              " --gt " + (o.out_dir / "scene_mesh.ply").string() + " --out " + (dir / "eval").string() +
                              " --density_per_m2 1 --quiet",
                          &log),
      0)
      << log;
  const nlohmann::json acc = ReadJson(dir / "eval" / "metrics.json")["accuracy"];
  EXPECT_LT(acc["median"].get<double>(), 0.6) << acc.dump();
}

// Share of the points of `a` with a point of `b` within `radius` (a grid of radius-sized cells).
double MvsCliShareWithin(const Mesh& a, const Mesh& b, double radius) {
  std::map<std::tuple<int, int, int>, std::vector<size_t>> grid;
  const auto cell = [&](const Eigen::Vector3f& p) {
    return std::make_tuple(static_cast<int>(std::floor(p.x() / radius)), static_cast<int>(std::floor(p.y() / radius)),
                           static_cast<int>(std::floor(p.z() / radius)));
  };
  for (size_t i = 0; i < b.num_vertices(); ++i) grid[cell(b.vertices[i])].push_back(i);
  size_t near = 0;
  for (const Eigen::Vector3f& p : a.vertices) {
    const auto [cx, cy, cz] = cell(p);
    bool found = false;
    for (int dx = -1; dx <= 1 && !found; ++dx)
      for (int dy = -1; dy <= 1 && !found; ++dy)
        for (int dz = -1; dz <= 1 && !found; ++dz) {
          const auto it = grid.find({cx + dx, cy + dy, cz + dz});
          if (it == grid.end()) continue;
          for (size_t j : it->second) found = found || (b.vertices[j] - p).norm() <= radius;
        }
    near += found;
  }
  return a.num_vertices() == 0 ? 0.0 : static_cast<double>(near) / a.num_vertices();
}

// Where the colmap binary is installed: `colmap stereo_fusion` runs unchanged on mvs_depth's dense
// layout (its sparse/ points3D give the overlapping images) and its cloud agrees with fused.ply
// (the same limits: min_num_pixels 3, normals within 30 deg; COLMAP takes medians where fused.ply
// takes means).
TEST(MvsDepthCli, ColmapStereoFusionOnTheDenseLayoutAgreesWithFusedPly) {
  if (testing::RunCommand("colmap help > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "the colmap binary is not installed (Debian package colmap)";
  const fs::path dir = testing::ScratchDir();
  const fs::path data = TerrainDataset(dir / "data");
  const fs::path out = dir / "out";
  std::string log;
  ASSERT_EQ(testing::RunCommand(Tool() + " --dataset " + data.string() + " --out " + out.string() + kFastFlags +
                                    " --no_eval --max_frames 5",
                                &log),
            0)
      << log;
  ASSERT_EQ(testing::RunCommand("colmap stereo_fusion --workspace_path " + out.string() +
                                    " --workspace_format COLMAP --input_type geometric --output_path " +
                                    (out / "colmap_fused.ply").string() +
                                    " --StereoFusion.min_num_pixels 3 --StereoFusion.max_normal_error 30 "
                                    "--StereoFusion.num_threads 1",
                                &log),
            0)
      << log;
  auto ours = io::ReadPly(out / "fused.ply");
  auto theirs = io::ReadPly(out / "colmap_fused.ply");
  ASSERT_TRUE(ours.ok() && theirs.ok()) << log;
  ASSERT_GT(theirs->num_vertices(), 0u) << log;
  const double ratio = static_cast<double>(theirs->num_vertices()) / ours->num_vertices();
  EXPECT_GT(ratio, 0.8);
  EXPECT_LT(ratio, 1.25);
  // Within 0.3 m (0.5 % of the 60 m depth, half the fusion depth limit).
  EXPECT_GT(MvsCliShareWithin(*theirs, *ours, 0.3), 0.95);
  EXPECT_GT(MvsCliShareWithin(*ours, *theirs, 0.3), 0.95);
}

// A geo-referenced terrain survey (the generator's --geo: geo.json, geodetic.csv) whose first
// frames are one straight line and whose last ones turn onto the next line (so the camera
// centres with a fix are not collinear): 0.5 Hz, 12 m between frames, 160 m terrain.
fs::path GeoTerrainDataset(const fs::path& dir) { return TerrainDataset(dir, 12, 0.5, 160.0, true); }

// Median of estimate / truth over the pixels where both are > 0, and the share within 1 %.
std::pair<double, double> MvsCliDepthRatio(const DepthImage& est, const DepthImage& truth) {
  std::vector<double> r;
  size_t within = 0;
  for (size_t i = 0; i < est.num_pixels(); ++i) {
    if (!(est.data()[i] > 0 && truth.data()[i] > 0)) continue;
    r.push_back(est.data()[i] / truth.data()[i]);
    within += std::abs(r.back() - 1.0) <= 0.01;
  }
  if (r.empty()) return {0.0, 0.0};
  std::nth_element(r.begin(), r.begin() + static_cast<std::ptrdiff_t>(r.size() / 2), r.end());
  return {r[r.size() / 2], static_cast<double>(within) / r.size()};
}

// The poses in an arbitrary frame at an arbitrary scale (x 0.37, as a monocular model or a COLMAP
// workspace would have them): --geo with the generator's geodetic.csv maps them back to ENU, so the
// depth maps are metric (against the generator's exact depth) and fused.ply lies on its terrain.
TEST(MvsDepthCli, GeoFixesMakeAScaledTrajectoryMetricAndWriteTheWgs84Origin) {
  const fs::path dir = testing::ScratchDir();
  const fs::path data = GeoTerrainDataset(dir / "data");
  auto gt = io::ReadTrajectory(data / "groundtruth.txt");
  ASSERT_TRUE(gt.ok()) << gt.status().ToString();
  const Sim3d input_from_enu(0.37,
                             Eigen::Quaterniond(Eigen::AngleAxisd(2.1, Eigen::Vector3d(0.2, 0.9, -0.4).normalized())),
                             Eigen::Vector3d(4.0, -7.5, 1.25));
  Trajectory scaled = *gt;
  for (size_t i = 0; i < scaled.size(); ++i) scaled.mutable_pose(i) = input_from_enu.TransformPose(gt->pose(i));
  ASSERT_TRUE(io::WriteTrajectory(dir / "scaled.txt", scaled).ok());
  const nlohmann::json synth_geo = ReadJson(data / "geo.json");
  const nlohmann::json& so = synth_geo["origin"];
  char origin[128];
  std::snprintf(origin, sizeof(origin), "%.17g,%.17g,%.17g", so["lat_deg"].get<double>(), so["lon_deg"].get<double>(),
                so["alt_m"].get<double>());
  const std::string base = Tool() + " --dataset " + data.string() + " --trajectory " + (dir / "scaled.txt").string() +
                           kFastFlags + " --max_frames 5 --no_colmap_layout";
  const fs::path out = dir / "out";
  std::string log;
  ASSERT_EQ(testing::RunCommand(base + " --geo " + (data / "geodetic.csv").string() + " --geo_origin " + origin +
                                    " --out " + out.string(),
                                &log),
            0)
      << log;
  const nlohmann::json run = ReadJson(out / "run.json");
  const nlohmann::json& geo = run["results"]["geo"];
  ASSERT_TRUE(geo.is_object()) << run["results"].dump();
  // The Sim(3) is the inverse of the one applied: scale 1 / 0.37 (geodetic.csv: 1e-10 deg, 0.1 mm).
  EXPECT_NEAR(geo["enu_from_input"]["scale"].get<double>(), 1.0 / 0.37, 1e-5);
  EXPECT_LT(geo["residual"]["rms_m"].get<double>(), 1e-3);
  EXPECT_EQ(geo["residual"]["fixes"].get<size_t>(), 12u);  // all frames' fixes, not only the 5 selected
  EXPECT_EQ(geo["residual"]["inliers"].get<size_t>(), 12u);
  const nlohmann::json ours = ReadJson(out / "geo.json");
  for (const char* k : {"lat_deg", "lon_deg", "alt_m"})
    EXPECT_DOUBLE_EQ(ours["origin"][k].get<double>(), so[k].get<double>()) << k;
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(ours["ecef_from_enu"]["translation"][i].get<double>(),
                synth_geo["ecef_from_enu"]["translation"][i].get<double>(), 1e-6);
  for (int i = 0; i < 4; ++i)
    EXPECT_NEAR(ours["ecef_from_enu"]["rotation_xyzw"][i].get<double>(),
                synth_geo["ecef_from_enu"]["rotation_xyzw"][i].get<double>(), 1e-9);
  // Metric depth against the generator's exact depth (depth_exact/<frame>.pfm).
  for (const auto& k : run["results"]["keyframes"]) {
    const std::string name = k["frame"];
    auto est = io::ReadFloatPfm(out / "depth" / (name + ".pfm"));
    auto truth = io::ReadFloatPfm(data / "depth_exact" / (name + ".pfm"));
    ASSERT_TRUE(est.ok() && truth.ok()) << name;
    const auto [ratio, within] = MvsCliDepthRatio(*est, *truth);
    EXPECT_NEAR(ratio, 1.0, 0.002) << name;
    EXPECT_GE(within, 0.8) << name;
  }
  EXPECT_GE(run["results"]["depth_metrics"]["within_1pct"].get<double>(), 0.85);
  // fused.ply in ENU at the generator's origin, i.e. the generator's world: on its terrain mesh;
  // its header names the origin.
  std::ifstream ply(out / "fused.ply", std::ios::binary);
  std::string header(600, '\0');
  ply.read(header.data(), static_cast<std::streamsize>(header.size()));
  EXPECT_NE(header.find("at WGS84 lat 47.3769000000 lon 8.5417000000 alt 408.0000"), std::string::npos) << header;
  ASSERT_EQ(testing::RunCommand(testing::ToolPath("eval_completeness") + " --rec " + (out / "fused.ply").string() +
                                    " --gt " + (data / "scene_mesh.ply").string() + " --out " +
                                    (dir / "eval").string() + " --density_per_m2 1 --quiet",
                                &log),
            0)
      << log;
  EXPECT_LT(ReadJson(dir / "eval" / "metrics.json")["accuracy"]["median"].get<double>(), 0.6);
  // Bad fix files exit 2 naming file:line before any MVS: a name matching no frame, a missing
  // column, NaN, a latitude out of range; the first 5 fixes alone (one straight line) are collinear.
  const std::pair<std::string, std::string> bad[] = {
      {"1.000000,47.3,8.5,400\nnot_a_frame,47.3,8.5,400\n", "bad.csv:2: 'not_a_frame' names no frame"},
      {"1.000000,47.3,8.5\n", "bad.csv:1: 3 column(s)"},
      {"1.000000,47.3,8.5,400\n3.000000,NaN,8.5,400\n", "bad.csv:2: lat 'NaN'"},
      {"1.000000,97.3,8.5,400\n", "bad.csv:1: lat 97.3 is outside"},
  };
  for (const auto& [text, what] : bad) {
    std::ofstream(dir / "bad.csv") << text;
    EXPECT_EQ(
        testing::RunCommand(base + " --geo " + (dir / "bad.csv").string() + " --out " + (dir / "bad").string(), &log),
        2)
        << log;
    EXPECT_NE(log.find(what), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(dir / "bad"));
  }
  std::ifstream full(data / "geodetic.csv");
  std::ofstream line(dir / "line.csv");
  std::string l;
  for (int i = 0; i < 6 && std::getline(full, l); ++i) line << l << "\n";  // comment + frames 0-4
  line.close();
  EXPECT_EQ(
      testing::RunCommand(base + " --geo " + (dir / "line.csv").string() + " --out " + (dir / "bad").string(), &log),
      2);
  EXPECT_NE(log.find("collinear"), std::string::npos) << log;
}

void MvsCliWriteText(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

void MvsCliWriteImage(const fs::path& p) {
  ColorImage im(8, 6, 3, 0);
  for (size_t i = 0; i < im.num_pixels() * 3; ++i) im.data()[i] = static_cast<uint8_t>(i * 7);
  ASSERT_TRUE(io::WriteColorImage(p, im).ok()) << p;
}

// dataset convert --to colmap on the calibrated-view layouts (Middlebury multi-view, Strecha;
// tiny sets as tests/datasets/calibrated_views_test.cc writes them): the workspace that
// mvs_depth --workspace reads back has the reader's camera and every image's pose.
TEST(MvsDepthCli, DatasetConvertToColmapOnMiddleburyAndStrechaSets) {
  const fs::path dir = testing::ScratchDir();
  const fs::path mview = dir / "mview", strecha = dir / "strecha";
  fs::create_directories(mview);
  for (const char* n : {"v01.png", "v02.png", "v03.png"}) MvsCliWriteImage(mview / n);
  const std::string k = "100 0 4 0 110 3 0 0 1";
  MvsCliWriteText(mview / "toy_par.txt", "3\nv01.png " + k + " 1 0 0 0 1 0 0 0 1 0 0 2\nv02.png " + k +
                                             " 0 -1 0 1 0 0 0 0 1 0.5 0 2\nv03.png " + k +
                                             " 1 0 0 0 0 -1 0 1 0 0.1 -0.2 2.5\n");
  fs::create_directories(strecha / "images");
  fs::create_directories(strecha / "gt_dense_cameras");
  for (const char* n : {"0000.png", "0001.png"}) MvsCliWriteImage(strecha / "images" / n);
  MvsCliWriteText(strecha / "gt_dense_cameras" / "0000.png.camera",
                  "100 0 4\n0 110 3\n0 0 1\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 0 -2\n8 6\n");
  MvsCliWriteText(strecha / "gt_dense_cameras" / "0001.png.camera",
                  "100 0 4\n0 110 3\n0 0 1\n0 0 0\n0 -1 0\n1 0 0\n0 0 1\n1 2 -3\n8 6\n");
  for (const auto& [set, layout] : {std::pair{mview, "middlebury_mview"}, std::pair{strecha, "strecha"}}) {
    auto src = datasets::OpenDataset(set);
    ASSERT_TRUE(src.ok()) << src.status().ToString();
    ASSERT_EQ((*src)->layout(), layout);
    const fs::path ws = dir / (std::string(layout) + "_ws");
    std::string log;
    ASSERT_EQ(testing::RunCommand(testing::ToolPath("dataset") + " convert " + set.string() + " " + ws.string() +
                                      " --to colmap --quiet",
                                  &log),
              0)
        << log;
    auto w = ReadColmapWorkspace(ws);
    ASSERT_TRUE(w.ok()) << w.status().ToString();
    ASSERT_EQ(w->images.size(), (*src)->size()) << layout;
    const Camera& c = (*src)->camera();
    EXPECT_NEAR(w->camera.fx, c.fx, 1e-12);
    EXPECT_NEAR(w->camera.fy, c.fy, 1e-12);
    EXPECT_NEAR(w->camera.cx, c.cx, 1e-12);
    EXPECT_NEAR(w->camera.cy, c.cy, 1e-12);
    EXPECT_EQ(w->camera.width, c.width);
    for (size_t i = 0; i < (*src)->size(); ++i) {
      const ColmapWorkspaceImage& im = w->images[i];
      EXPECT_EQ(im.name, (*src)->frame_name(i) + ".png");  // the frame names, not stamps
      const auto pose = (*src)->ground_truth()->Interpolate((*src)->stamp(i));
      ASSERT_TRUE(pose.has_value());
      EXPECT_LT((im.world_from_cam.translation - pose->translation).norm(), 1e-12) << layout << " " << i;
      EXPECT_LT(im.world_from_cam.rotation.angularDistance(pose->rotation), 1e-12) << layout << " " << i;
      auto img = io::ReadColorImage(im.path);
      ASSERT_TRUE(img.ok()) << img.status().ToString();
      EXPECT_EQ(img->width(), 8);
    }
  }
}

TEST(MvsDepthCli, BadInputExitsWithCode2AndOneLine) {
  const fs::path dir = testing::ScratchDir();
  const fs::path data = TerrainDataset(dir / "data");
  std::string log;
  // No dataset folder.
  EXPECT_EQ(testing::RunCommand(Tool() + " --dataset " + (dir / "absent").string() + " --out " +
                                    (dir / "o1").string() + " --quiet",
                                &log),
            2)
      << log;
  // Bad range.
  EXPECT_EQ(testing::RunCommand(Tool() + " --dataset " + data.string() + " --out " + (dir / "o2").string() +
                                    " --min_depth_m 50 --max_depth_m 10 --quiet",
                                &log),
            2);
  EXPECT_NE(log.find("--min_depth_m"), std::string::npos) << log;
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
  // A missing colour image of the first keyframe.
  const fs::path broken = dir / "broken";
  fs::copy(data, broken, fs::copy_options::recursive);
  for (const auto& e : fs::directory_iterator(broken / "rgb")) {
    if (e.path().filename().string().rfind("1.000000", 0) == 0) fs::remove(e.path());
  }
  EXPECT_EQ(testing::RunCommand(Tool() + " --dataset " + broken.string() + " --out " + (dir / "o3").string() +
                                    kFastFlags,
                                &log),
            2)
      << log;
  EXPECT_NE(log.find("1.000000"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir / "o3" / "run.json"));
  // No poses: the dataset without its ground truth and no --trajectory.
  const fs::path unposed = dir / "unposed";
  fs::copy(data, unposed, fs::copy_options::recursive);
  fs::remove(unposed / "groundtruth.txt");
  EXPECT_EQ(testing::RunCommand(Tool() + " --dataset " + unposed.string() + " --out " + (dir / "o4").string() +
                                    " --quiet",
                                &log),
            2)
      << log;
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
  // dataset convert --to colmap needs the poses too.
  EXPECT_EQ(testing::RunCommand(testing::ToolPath("dataset") + " convert " + unposed.string() + " " +
                                    (dir / "o5").string() + " --to colmap --quiet",
                                &log),
            2)
      << log;
  EXPECT_NE(log.find("ground truth"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir / "o5"));
}

}  // namespace
}  // namespace semslam::mvs
