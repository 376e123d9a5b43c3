// map_objects on a tiny generated sequence (160x120, 20 frames 1 s apart) with the generator's own
// instances/ as the observations: every furniture object the sequence sees is found once with its
// class, and those it sees whole (the box of their visible exact-depth points covers their
// geometry's box: IoU >= 0.8) have their centre within 5 cm and IoU >= 0.5 against the exact box
// of their scene geometry; and the tool's acceptance interface (`map_objects --dataset SYN --segmentation SYN
// --out OUT`) with a bad-input case.
#include <map>

#include <algorithm>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "semslam/core/file_util.h"
#include "semslam/core/label_set.h"
#include "semslam/core/progress.h"
#include "semslam/datasets/frame_source.h"
#include "semslam/io/object_map_io.h"
#include "semslam/io/ply.h"
#include "semslam/io/segmentation_folder.h"
#include "semslam/objects/box_fit.h"
#include "semslam/objects/map_objects.h"
#include "semslam/synth/synth.h"
#include "test_paths.h"

namespace semslam {
namespace {
namespace fs = std::filesystem;

// A scene object of the sequence: the exact box of its geometry and how well the frames see it.
struct MapObjectsTruth {
  std::string name;
  OrientedBox3 box;         // of its scene geometry (all its mesh vertices)
  size_t frames_seen = 0;   // frames with at least 100 of its pixels
  double completeness = 0;  // IoU of the box of its visible points (exact depth) and `box`
};

// The generated sequence, shared by the tests of this file (generated once per process).
struct MapObjectsSequence {
  fs::path dir;
  std::map<uint32_t, MapObjectsTruth> furniture;  // by instance id
};

const MapObjectsSequence& SyntheticSequence() {
  static const MapObjectsSequence seq = [] {
    MapObjectsSequence s;
    s.dir = testing::ScratchRoot() / "map_objects_sequence";
    fs::remove_all(s.dir);
    synth::SynthOptions o;
    o.out_dir = s.dir;
    o.frames = 20;
    o.camera_rate_hz = 1.0;
    o.width = 160;
    o.height = 120;
    o.seed = 3;
    o.progress = SilentProgress();
    auto setup = synth::PrepareSynth(o);
    EXPECT_TRUE(setup.ok()) << setup.status().ToString();
    auto run = synth::RunSynth(o);
    EXPECT_TRUE(run.ok()) << run.status().ToString();
    if (!setup.ok() || !run.ok()) return s;
    const synth::Scene& scene = setup->scene;
    const std::set<uint16_t> furniture = {indoor::kTable, indoor::kChair, indoor::kSofa,
                                          indoor::kBed,   indoor::kCabinet, indoor::kShelf};
    std::map<uint32_t, std::vector<Eigen::Vector3f>> vertices;
    for (size_t f = 0; f < scene.num_faces(); ++f) {
      const uint32_t inst = scene.face_instances[f];
      if (inst == 0 || !furniture.count(scene.objects[inst - 1].label)) continue;
      for (uint32_t v : scene.faces[f]) vertices[inst].push_back(scene.vertices[v].cast<float>());
    }
    for (const auto& [inst, pts] : vertices)
      s.furniture[inst] = {scene.objects[inst - 1].name, objects::FitGravityAlignedBox(pts), 0};
    auto folder = io::SegmentationFolderReader::Open(s.dir);
    auto source = datasets::OpenDataset(s.dir);
    EXPECT_TRUE(folder.ok() && source.ok());
    if (!folder.ok() || !source.ok()) return s;
    std::map<uint32_t, std::vector<Eigen::Vector3f>> visible;
    for (size_t i = 0; i < (*source)->size(); ++i) {
      auto frame = (*source)->Read(i);
      EXPECT_TRUE(frame.ok()) << frame.status().ToString();
      auto img = folder->ReadInstances(frame->name);
      EXPECT_TRUE(img.ok()) << img.status().ToString();
      if (!frame.ok() || !img.ok() || !frame->gt_world_from_cam) continue;
      std::map<uint32_t, size_t> pixels;
      for (int y = 0; y < img->height(); ++y)
        for (int x = 0; x < img->width(); ++x) {
          const uint16_t inst = img->at(x, y);
          const float d = frame->depth.at(x, y);
          if (!s.furniture.count(inst) || !(d > 0)) continue;
          ++pixels[inst];
          auto p = frame->camera.Backproject(Eigen::Vector2d(x, y), d);
          if (p) visible[inst].push_back((*frame->gt_world_from_cam * *p).cast<float>());
        }
      for (auto& [inst, t] : s.furniture) t.frames_seen += pixels[inst] >= 100;
    }
    for (auto& [inst, t] : s.furniture)
      t.completeness = BoxIoU(objects::FitGravityAlignedBox(visible[inst]), t.box);
    return s;
  }();
  return seq;
}

TEST(MapObjectsSynthetic, FindsEachWellSeenFurnitureObjectOnceWithItsClassAndBox) {
  const MapObjectsSequence& seq = SyntheticSequence();
  ASSERT_FALSE(seq.furniture.empty());
  objects::MapObjectsOptions o;
  o.dataset = seq.dir;
  o.segmentation_dir = seq.dir;
  o.out_dir = testing::ScratchDir() / "out";
  o.progress = SilentProgress();
  auto summary = objects::RunMapObjects(o);
  ASSERT_TRUE(summary.ok()) << summary.status().ToString();
  EXPECT_EQ(summary->frames_used, 20u);
  EXPECT_EQ(summary->dynamic_objects, 0u);  // the generator's scene is static
  auto map = io::ReadObjectMapJson(o.out_dir / "objects.json");
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  size_t found = 0, whole = 0, partial = 0;
  for (const auto& [inst, truth] : seq.furniture) {
    // Map objects of the truth's class whose box centre lies inside the truth's box.
    std::vector<const io::MapObjectRecord*> hits;
    for (const auto& r : map->objects) {
      const Eigen::Vector3d d = r.box.center - truth.box.center;
      const Eigen::Vector2d local = Eigen::Rotation2Dd(-truth.box.yaw) * d.head<2>();
      if (r.class_name == truth.name && std::abs(local.x()) < truth.box.size.x() / 2 &&
          std::abs(local.y()) < truth.box.size.y() / 2 && std::abs(d.z()) < truth.box.size.z() / 2)
        hits.push_back(&r);
    }
    std::cout << truth.name << " (instance " << inst << "): seen in " << truth.frames_seen
              << " frames, completeness " << truth.completeness << ", " << hits.size() << " map object(s)";
    for (const auto* h : hits)
      std::cout << " [centre error " << (h->box.center - truth.box.center).norm() << " m, IoU "
                << BoxIoU(h->box, truth.box) << ", yaw error " << BoxYawError(h->box.yaw, truth.box.yaw) << "]";
    std::cout << "\n";
    if (truth.frames_seen < 2) continue;  // objects are written after 2 observations
    ++found;
    EXPECT_EQ(hits.size(), 1u) << truth.name << " " << inst;
    if (hits.size() == 1 && truth.completeness < 0.8) {
      // Seen only in part (the cabinet: its visible points' box has IoU 0.22 with its geometry's):
      // the face-normal yaw and the support completion still give its whole box.
      ++partial;
      EXPECT_LT((hits[0]->box.center - truth.box.center).norm(), 0.05) << truth.name << " " << inst;
      EXPECT_GT(BoxIoU(hits[0]->box, truth.box), 0.8) << truth.name << " " << inst;
    }
    if (hits.size() != 1 || truth.completeness < 0.8) continue;
    ++whole;
    EXPECT_LT((hits[0]->box.center - truth.box.center).norm(), 0.05) << truth.name << " " << inst;
    EXPECT_GT(BoxIoU(hits[0]->box, truth.box), 0.5) << truth.name << " " << inst;
  }
  EXPECT_GE(found, 5u);
  EXPECT_GE(whole, 3u);
  EXPECT_GE(partial, 1u);
}

TEST(MapObjectsTool, AcceptanceInterfaceOnTheGeneratorsFolder) {
  const MapObjectsSequence& seq = SyntheticSequence();
  const fs::path out = testing::ScratchDir() / "out";
  std::string log;
  ASSERT_EQ(testing::RunCommand(testing::ToolPath("map_objects") + " --dataset " + testing::ShellQuoted(seq.dir) +
                                    " --segmentation " + testing::ShellQuoted(seq.dir) + " --out " +
                                    testing::ShellQuoted(out) + " --quiet",
                                &log),
            0)
      << log;
  auto text = ReadFileToString(out / "objects.json");
  ASSERT_TRUE(text.ok());
  const auto j = nlohmann::json::parse(*text);
  ASSERT_FALSE(j["objects"].empty());
  for (const auto& obj : j["objects"]) {
    EXPECT_TRUE(obj["class"].is_string());
    EXPECT_EQ(obj["center"].size(), 3u);
    EXPECT_EQ(obj["size"].size(), 3u);
    EXPECT_TRUE(obj["yaw"].is_number());
  }
  auto tracks = io::ReadTracksTxt(out / "tracks.txt");
  ASSERT_TRUE(tracks.ok()) << tracks.status().ToString();
  EXPECT_FALSE(tracks->empty());
  auto boxes = io::ReadPly(out / "boxes.ply");
  ASSERT_TRUE(boxes.ok()) << boxes.status().ToString();
  EXPECT_EQ(boxes->num_vertices(), 8 * j["objects"].size());
  auto points = io::ReadPly(out / "objects.ply");
  ASSERT_TRUE(points.ok()) << points.status().ToString();
  EXPECT_TRUE(points->has_instances() && points->has_labels());
  auto run = ReadFileToString(out / "run.json");
  ASSERT_TRUE(run.ok());
  const auto r = nlohmann::json::parse(*run);
  EXPECT_EQ(r["results"]["objects"], j["objects"].size());
  EXPECT_EQ(r["options"]["segmentation_dir"], seq.dir.string());
  // dynamic/: a segmentation folder with a mask per frame; nothing moves here, so all are empty.
  auto masks = io::SegmentationFolderReader::Open(out / "dynamic");
  ASSERT_TRUE(masks.ok()) << masks.status().ToString();
  const auto set = masks->ReadLabelSet();
  ASSERT_TRUE(set.ok());
  ASSERT_NE(set->FindByName("dynamic"), nullptr);
  size_t frames = 0;
  for (const auto& e : fs::directory_iterator(out / "dynamic" / "labels")) {
    const auto mask = masks->ReadLabels(e.path().stem().string());
    ASSERT_TRUE(mask.ok()) << mask.status().ToString();
    EXPECT_EQ(*std::max_element(mask->data(), mask->data() + mask->num_pixels()), 0) << e.path();
    ++frames;
  }
  EXPECT_EQ(frames, r["results"]["frames_used"].get<size_t>());
}

// --cooccurrence with the shipped table: the CRF runs over the map (run.json counts its edges)
// and, the generator's instance labels being right, changes no class; a malformed table is exit 2
// naming it, with no output.
TEST(MapObjectsTool, CooccurrenceCrfKeepsCorrectClassesAndRejectsABadTable) {
  const MapObjectsSequence& seq = SyntheticSequence();
  const fs::path dir = testing::ScratchDir();
  const fs::path table = testing::SourceDir() / "configs" / "objects" / "cooccurrence_synth.csv";
  const std::string base = testing::ToolPath("map_objects") + " --quiet --dataset " + testing::ShellQuoted(seq.dir) +
                           " --segmentation " + testing::ShellQuoted(seq.dir);
  std::string log;
  ASSERT_EQ(testing::RunCommand(base + " --out " + testing::ShellQuoted(dir / "plain"), &log), 0) << log;
  ASSERT_EQ(testing::RunCommand(base + " --cooccurrence " + testing::ShellQuoted(table) + " --out " +
                                    testing::ShellQuoted(dir / "crf"), &log), 0) << log;
  const auto plain = nlohmann::json::parse(*ReadFileToString(dir / "plain" / "objects.json"));
  const auto crf = nlohmann::json::parse(*ReadFileToString(dir / "crf" / "objects.json"));
  ASSERT_EQ(plain["objects"].size(), crf["objects"].size());
  for (size_t i = 0; i < plain["objects"].size(); ++i) EXPECT_EQ(plain["objects"][i]["class"], crf["objects"][i]["class"]);
  const auto run = nlohmann::json::parse(*ReadFileToString(dir / "crf" / "run.json"));
  EXPECT_GT(run["results"]["crf_edges"].get<size_t>(), 0u);
  EXPECT_EQ(run["results"]["crf_relabelled"].get<size_t>(), 0u);
  EXPECT_EQ(run["options"]["cooccurrence"], table.string());
  ASSERT_TRUE(AtomicWriteString(dir / "bad.csv", "class_a,class_b,count\nchair,table\n").ok());
  EXPECT_EQ(testing::RunCommand(base + " --cooccurrence " + testing::ShellQuoted(dir / "bad.csv") + " --out " +
                                    testing::ShellQuoted(dir / "bad"), &log), 2) << log;
  EXPECT_NE(log.find("bad.csv:2"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir / "bad"));
}

TEST(MapObjectsTool, MissingSegmentationFolderIsExitTwoNamingIt) {
  const MapObjectsSequence& seq = SyntheticSequence();
  const fs::path dir = testing::ScratchDir();
  std::string log;
  EXPECT_EQ(testing::RunCommand(testing::ToolPath("map_objects") + " --dataset " + testing::ShellQuoted(seq.dir) +
                                    " --segmentation " + testing::ShellQuoted(dir / "nosuch") + " --out " +
                                    testing::ShellQuoted(dir / "out"),
                                &log),
            2)
      << log;
  EXPECT_NE(log.find((dir / "nosuch").string()), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

}  // namespace
}  // namespace semslam
