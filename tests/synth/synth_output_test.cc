// RunSynth end to end: the synth layout, file contents read back through libs/io, byte-identical
// output for the same seed (also with a different number of threads), and the CLI.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include "semslam/core/file_util.h"
#include "semslam/core/label_set.h"
#include "semslam/io/image_io.h"
#include "semslam/io/imu_io.h"
#include "semslam/io/ply.h"
#include "semslam/io/trajectory_io.h"
#include "semslam/synth/renderer.h"
#include "semslam/synth/synth.h"
#include "test_paths.h"

namespace semslam::synth {
namespace {

namespace fs = std::filesystem;

// FNV-1a 64 of every file under dir, by relative path.
std::map<std::string, uint64_t> HashTree(const fs::path& dir) {
  std::map<std::string, uint64_t> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    auto content = ReadFileToString(e.path());
    EXPECT_TRUE(content.ok());
    uint64_t h = 1469598103934665603ull;
    for (unsigned char c : *content) h = (h ^ c) * 1099511628211ull;
    out[fs::relative(e.path(), dir).string()] = h;
  }
  return out;
}

SynthOptions SmallOptions(const fs::path& out) {
  SynthOptions o;
  o.out_dir = out;
  o.frames = 4;
  o.width = 80;
  o.height = 60;
  o.seed = 5;
  return o;
}

size_t CountDataLines(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  size_t n = 0;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#') ++n;
  return n;
}

TEST(SynthOutput, WritesTheSynthLayout) {
  const fs::path dir = testing::ScratchDir() / "seq";
  SynthOptions o = SmallOptions(dir);
  auto sum = RunSynth(o);
  ASSERT_TRUE(sum.ok()) << sum.status().ToString();
  EXPECT_EQ(sum->frames, 4u);
  for (const char* f : {"semslam_synth.json", "calibration.yaml", "rgb.txt", "depth.txt", "groundtruth.txt", "imu.csv",
                        "imu_groundtruth.csv", "scene_mesh.ply", "labels.csv"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  EXPECT_EQ(CountDataLines(dir / "rgb.txt"), 4u);
  EXPECT_EQ(CountDataLines(dir / "depth.txt"), 4u);
  // Frame stamps: 1 s + round(i * 1e6 / 30) us.
  auto gt = io::ReadTrajectory(dir / "groundtruth.txt");
  ASSERT_TRUE(gt.ok()) << gt.status().ToString();
  ASSERT_EQ(gt->size(), 4u);
  EXPECT_EQ(gt->stamp(0), 1000000000);
  EXPECT_EQ(gt->stamp(1), 1033333000);
  EXPECT_EQ(gt->stamp(3), 1100000000);
  auto setup = PrepareSynth(o);
  ASSERT_TRUE(setup.ok());
  for (size_t i = 0; i < 4; ++i) {
    const std::string name = StampName(gt->stamp(i)) + ".png";
    auto rgb = io::ReadColorImage(dir / "rgb" / name);
    ASSERT_TRUE(rgb.ok()) << rgb.status().ToString();
    EXPECT_EQ(rgb->width(), 80);
    auto raw = io::ReadRawDepthPng(dir / "depth" / name);
    ASSERT_TRUE(raw.ok());
    auto labels = io::ReadLabelPng(dir / "labels" / name);
    ASSERT_TRUE(labels.ok());
    auto inst = io::ReadLabelPng(dir / "instances" / name);
    ASSERT_TRUE(inst.ok());
    // Ground-truth pose equals the generator's camera pose; depth is 5000 units per metre.
    EXPECT_LT(TranslationDistance(gt->pose(i), setup->WorldFromCam(gt->stamp(i))), 1e-6);
    const Renderer renderer(setup->scene);
    const RenderedFrame f = renderer.Render(RenderCamera(setup->camera), setup->WorldFromCam(gt->stamp(i)));
    for (int y = 0; y < 60; y += 7)
      for (int x = 0; x < 80; x += 7) {
        EXPECT_EQ(raw->at(x, y), static_cast<uint16_t>(std::lround(f.depth.at(x, y) * 5000.0)));
        EXPECT_EQ(labels->at(x, y), f.labels.at(x, y));
        EXPECT_EQ(inst->at(x, y), f.instances.at(x, y));
      }
  }
  auto imu = io::ReadImuCsv(dir / "imu.csv");
  ASSERT_TRUE(imu.ok()) << imu.status().ToString();
  EXPECT_EQ(imu->size(), sum->imu_samples);
  EXPECT_LE(imu->front().t_ns, gt->stamp(0));
  EXPECT_GE(imu->back().t_ns, gt->stamp(3));
  EXPECT_EQ(CountDataLines(dir / "imu_groundtruth.csv"), imu->size());
  auto mesh = io::ReadPly(dir / "scene_mesh.ply");
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  EXPECT_EQ(mesh->num_faces(), sum->triangles);
  EXPECT_TRUE(mesh->has_labels() && mesh->has_instances() && mesh->has_colors());
  auto label_set = LabelSet::ReadCsv(dir / "labels.csv");
  ASSERT_TRUE(label_set.ok());
  EXPECT_EQ(label_set->size(), IndoorLabelSet().size());
}

TEST(SynthOutput, SameSeedGivesByteIdenticalFiles) {
  const fs::path root = testing::ScratchDir();
  SynthOptions o = SmallOptions(root / "a");
  o.depth_noise.enabled = true;
  o.color_noise.enabled = true;
  ASSERT_TRUE(RunSynth(o).ok());
  o.out_dir = root / "b";
  {
    tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
    ASSERT_TRUE(RunSynth(o).ok());
  }
  const auto a = HashTree(root / "a"), b = HashTree(root / "b");
  EXPECT_GE(a.size(), 9u + 4u * 4u);
  EXPECT_EQ(a, b);
  // Rerunning into the same folder replaces it with the same bytes.
  ASSERT_TRUE(RunSynth(o).ok());
  EXPECT_EQ(HashTree(root / "b"), a);
  // A different seed changes the content.
  o.out_dir = root / "c";
  o.seed = 6;
  ASSERT_TRUE(RunSynth(o).ok());
  const auto c = HashTree(root / "c");
  EXPECT_NE(c.at("scene_mesh.ply"), a.at("scene_mesh.ply"));
  EXPECT_NE(c.at("imu.csv"), a.at("imu.csv"));
}

// A dark stretch: the frames inside it are at 2 % brightness, the others and every depth image as
// without it; semslam_synth.json records it.
TEST(SynthOutput, DarkStretchDimsOnlyItsColourFrames) {
  const fs::path root = testing::ScratchDir();
  SynthOptions o = SmallOptions(root / "lit");
  o.frames = 6;
  ASSERT_TRUE(RunSynth(o).ok());
  o.out_dir = root / "dark";
  o.dark_start_s = 1.5 / 30.0;  // frames 2 and 3 (stamps 1/15 s and 1/10 s after the first)
  o.dark_duration_s = 2.0 / 30.0;
  ASSERT_TRUE(RunSynth(o).ok());
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(root / "lit" / "rgb")) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  ASSERT_EQ(names.size(), 6u);
  for (size_t i = 0; i < names.size(); ++i) {
    const auto lit = io::ReadColorImage(root / "lit" / "rgb" / names[i]);
    const auto dark = io::ReadColorImage(root / "dark" / "rgb" / names[i]);
    ASSERT_TRUE(lit.ok() && dark.ok());
    double sum_lit = 0, sum_dark = 0;
    for (size_t p = 0; p < lit->buffer().size(); ++p) {
      sum_lit += lit->buffer()[p];
      sum_dark += dark->buffer()[p];
    }
    if (i == 2 || i == 3) {
      EXPECT_LT(sum_dark, 0.03 * sum_lit) << names[i];
    } else {
      EXPECT_EQ(sum_dark, sum_lit) << names[i];
    }
    EXPECT_EQ(*ReadFileToString(root / "lit" / "depth" / names[i]), *ReadFileToString(root / "dark" / "depth" / names[i]));
  }
  const auto meta = nlohmann::json::parse(*ReadFileToString(root / "dark" / "semslam_synth.json"));
  EXPECT_DOUBLE_EQ(meta["options"]["dark"]["duration_s"].get<double>(), 2.0 / 30.0);
  o.dark_duration_s = -1;
  EXPECT_FALSE(RunSynth(o).ok());
}

TEST(SynthOutput, RefusesForeignNonEmptyFolderAndBadOptions) {
  const fs::path dir = testing::ScratchDir();
  std::ofstream(dir / "precious.txt") << "data";
  auto r = RunSynth(SmallOptions(dir));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(fs::exists(dir / "precious.txt"));
  SynthOptions o = SmallOptions(dir / "x");
  o.trajectory = "survey_nadir";  // terrain-only style in the indoor scene
  EXPECT_FALSE(o.Check().ok());
  o.trajectory = "rocket";
  EXPECT_FALSE(o.Check().ok());
  o = SmallOptions(dir / "x");
  o.frames = 0;
  EXPECT_FALSE(o.Check().ok());
}

// Sizes that would make the generator allocate absurd amounts are refused before anything is
// allocated or written, naming the option.
TEST(SynthOutput, AbsurdSizesAreErrorsNamingTheOption) {
  const fs::path dir = testing::ScratchDir();
  struct Case {
    std::function<void(SynthOptions*)> set;
    std::string needle;
  };
  const std::vector<Case> cases = {
      {[](SynthOptions* o) { o->width = 1000000; o->height = 1000000; }, "--width"},
      {[](SynthOptions* o) { o->frames = 2000000; }, "--frames"},
      {[](SynthOptions* o) { o->camera_rate_hz = 1e-6; }, "--camera_rate_hz"},
      {[](SynthOptions* o) { o->frames = 1000000; o->imu.rate_hz = 100000; }, "--imu_rate_hz"},
      {[](SynthOptions* o) { o->fx = 1e300; }, "--fx"},
      {[](SynthOptions* o) { o->cy = 1e300; }, "--cy"},
      {[](SynthOptions* o) { o->depth_noise.lateral_sigma_px = 1e300; }, "lateral_sigma_px"},
  };
  for (const auto& c : cases) {
    SynthOptions o = SmallOptions(dir / "x");
    c.set(&o);
    const Status st = o.Check();
    EXPECT_EQ(st.code(), StatusCode::kInvalidArgument) << c.needle;
    EXPECT_NE(st.message().find(c.needle), std::string::npos) << st.message();
    auto r = RunSynth(o);
    EXPECT_FALSE(r.ok()) << c.needle;
  }
  EXPECT_FALSE(fs::exists(dir / "x"));
}

TEST(SynthOutput, TerrainSurveyWithGeoReference) {
  const fs::path dir = testing::ScratchDir() / "terrain";
  SynthOptions o = SmallOptions(dir);
  o.scene = SceneKind::kTerrain;
  o.trajectory = "survey_oblique";
  o.geo_reference = true;
  auto sum = RunSynth(o);
  ASSERT_TRUE(sum.ok()) << sum.status().ToString();
  for (const char* f : {"geo.json", "groundtruth_ecef.txt", "geodetic.csv"}) EXPECT_TRUE(fs::exists(dir / f)) << f;
  auto gt = io::ReadTrajectory(dir / "groundtruth.txt");
  auto ecef = io::ReadTrajectory(dir / "groundtruth_ecef.txt");
  ASSERT_TRUE(gt.ok() && ecef.ok());
  // ECEF positions are ~Earth radius from the centre; distances between frames are preserved.
  EXPECT_NEAR(ecef->pose(0).translation.norm(), 6.367e6, 2e4);
  EXPECT_NEAR(TranslationDistance(gt->pose(0), gt->pose(3)), TranslationDistance(ecef->pose(0), ecef->pose(3)), 1e-3);
  // True depth as float PFM next to the 16-bit PNG (200 units per metre by default).
  const std::string stem = StampName(gt->stamp(0));
  auto pfm = io::ReadFloatPfm(dir / "depth_exact" / (stem + ".pfm"));
  ASSERT_TRUE(pfm.ok()) << pfm.status().ToString();
  auto raw = io::ReadRawDepthPng(dir / "depth" / (stem + ".png"));
  ASSERT_TRUE(raw.ok());
  int valid = 0;
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 80; ++x) {
      const float d = pfm->at(x, y);
      if (d <= 0) continue;
      ++valid;
      EXPECT_GT(d, 20.f);
      EXPECT_EQ(raw->at(x, y), static_cast<uint16_t>(std::lround(d * 200.0)));
    }
  EXPECT_GT(valid, 80 * 60 * 9 / 10);
}

TEST(SynthCli, DatasetSynthWritesTheLayoutAndInfoCountsFrames) {
  const fs::path tool = testing::BinDir() / "dataset";
  if (!fs::exists(tool)) GTEST_SKIP() << "the dataset tool is not built (" << tool.string() << ")";
  const fs::path root = testing::ScratchDir();
  const fs::path dir = root / "cli";
  std::string out;
  ASSERT_EQ(testing::RunCommand(tool.string() + " synth --out " + dir.string() + " --frames 5 --seed 7 --width 64 --height 48 --no_progress", &out), 0) << out;
  for (const char* f : {"depth", "labels", "imu.csv", "scene_mesh.ply", "run.json"}) EXPECT_TRUE(fs::exists(dir / f)) << f;
  ASSERT_EQ(testing::RunCommand(tool.string() + " info " + dir.string() + " --json", &out), 0) << out;
  const auto info = nlohmann::json::parse(out.substr(out.find('{')), nullptr, false);
  ASSERT_FALSE(info.is_discarded()) << out;
  ASSERT_TRUE(info.contains("frames")) << out;
  EXPECT_EQ(info["frames"].get<int>(), 5) << out;
  // Bad usage exits 2 with a one-line error and writes nothing.
  const fs::path bad = root / "bad";
  EXPECT_EQ(testing::RunCommand(tool.string() + " synth --out " + bad.string() + " --frames 0", &out), 2) << out;
  EXPECT_FALSE(fs::exists(bad / "semslam_synth.json"));
  // An absurd image size is an error naming the option, before any allocation (no bad_alloc).
  EXPECT_EQ(testing::RunCommand(tool.string() + " synth --out " + bad.string() + " --width 1000000 --height 1000000", &out),
            2)
      << out;
  EXPECT_NE(out.find("--width"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(bad / "semslam_synth.json"));
}

}  // namespace
}  // namespace semslam::synth
