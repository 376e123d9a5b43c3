// fuse_tsdf --labels over a segmentation folder that labels only some frames (as `segment --stride 10`
// writes it), on a dataset from the generator, run as docs/tools/fuse_tsdf.md shows.
#include <fstream>
#include <map>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "semslam/core/file_util.h"
#include "semslam/core/label_set.h"
#include "semslam/io/ply.h"
#include "semslam/io/segmentation_folder.h"
#include "test_paths.h"

namespace semslam {
namespace {
namespace fs = std::filesystem;

std::string Bin(const std::string& tool) { return (testing::BinDir() / tool).string(); }

// dataset synth (docs/synth.md), then a segmentation folder with the generator's labels of every
// 10th frame written through the codec (what `segment --stride 10` leaves). Returns the frame count.
size_t MakeStridedLabels(const fs::path& dir) {
  std::string log;
  EXPECT_EQ(testing::RunCommand(Bin("dataset") + " synth --out " + (dir / "data").string() +
                                    " --frames 20 --width 160 --height 120 --no_progress --quiet",
                                &log),
            0)
      << log;
  auto truth = io::SegmentationFolderReader::Open(dir / "data");
  EXPECT_TRUE(truth.ok()) << truth.status().ToString();
  io::SegmentationManifest m;
  m.model = "synth_labels";
  m.indoor_ids = true;
  auto writer = io::SegmentationFolderWriter::Create(dir / "seg", m, IndoorLabelSet());
  EXPECT_TRUE(writer.ok()) << writer.status().ToString();
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir / "data" / "labels")) names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  for (size_t i = 0; i < names.size(); i += 10) {
    auto labels = truth->ReadLabels(names[i]);
    EXPECT_TRUE(labels.ok()) << labels.status().ToString();
    EXPECT_TRUE(writer->WriteLabels(names[i], *labels).ok());
  }
  return names.size();
}

nlohmann::json RunJson(const fs::path& out) {
  auto text = ReadFileToString(out / "run.json");
  EXPECT_TRUE(text.ok());
  return nlohmann::json::parse(text.ok() ? *text : "{}");
}

TEST(FuseTsdfLabels, FramesWithoutLabelsAreFusedAsGeometryWithOneLine) {
  const fs::path dir = testing::ScratchDir();
  const size_t frames = MakeStridedLabels(dir);
  ASSERT_EQ(frames, 20u);
  std::string out;
  const std::string base = Bin("fuse_tsdf") + " --dataset " + (dir / "data").string() + " --labels " +
                           (dir / "seg").string() + " --voxel_size_m 0.05";
  ASSERT_EQ(testing::RunCommand(base + " --out " + (dir / "geometry").string(), &out), 0) << out;
  const std::string line = "fuse_tsdf: 18 of 20 frames have no label image in " + (dir / "seg" / "labels").string() +
                           " (fused as geometry only)";
  EXPECT_NE(out.find(line), std::string::npos) << out;
  const auto run = RunJson(dir / "geometry");
  EXPECT_EQ(run["results"]["frames_fused"], 20);
  EXPECT_EQ(run["results"]["frames_without_labels"], 18);
  EXPECT_EQ(run["options"]["frames_without_labels"], "geometry");
  auto mesh = io::ReadPly(dir / "geometry" / "mesh.ply");
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  ASSERT_TRUE(mesh->has_labels());
  size_t labelled = 0;
  for (uint16_t l : mesh->labels) labelled += l != indoor::kUnknown;
  EXPECT_GT(labelled, mesh->num_vertices() / 4);

  // skip: only the two labelled frames are fused (flag and config key).
  ASSERT_EQ(testing::RunCommand(base + " --frames_without_labels skip --out " + (dir / "skip").string(), &out), 0)
      << out;
  EXPECT_NE(out.find("18 of 20 frames have no label image"), std::string::npos) << out;
  EXPECT_NE(out.find("(skipped)"), std::string::npos) << out;
  EXPECT_EQ(RunJson(dir / "skip")["results"]["frames_fused"], 2);
  std::ofstream(dir / "skip.yaml") << "frames_without_labels: skip\n";
  ASSERT_EQ(testing::RunCommand(base + " --config " + (dir / "skip.yaml").string() + " --quiet --out " +
                                    (dir / "skip_config").string(),
                                &out),
            0)
      << out;
  EXPECT_EQ(RunJson(dir / "skip_config")["results"]["frames_fused"], 2);

  // error: the old behaviour on request, naming the missing label image.
  EXPECT_EQ(testing::RunCommand(base + " --frames_without_labels error --quiet --out " + (dir / "error").string(), &out),
            2)
      << out;
  EXPECT_NE(out.find((dir / "seg" / "labels").string()), std::string::npos) << out;
  EXPECT_EQ(testing::RunCommand(base + " --frames_without_labels sometimes --out " + (dir / "bad").string(), &out), 2)
      << out;
  EXPECT_NE(out.find("--frames_without_labels"), std::string::npos) << out;
}

// Every frame labelled: no line, and the mesh is byte-identical with every policy.
TEST(FuseTsdfLabels, FullyLabelledFoldersFuseAsBefore) {
  const fs::path dir = testing::ScratchDir();
  std::string log;
  ASSERT_EQ(testing::RunCommand(Bin("dataset") + " synth --out " + (dir / "data").string() +
                                    " --frames 6 --width 160 --height 120 --no_progress --quiet",
                                &log),
            0)
      << log;
  std::string out;
  const std::string base = Bin("fuse_tsdf") + " --dataset " + (dir / "data").string() + " --labels " +
                           (dir / "data").string() + " --voxel_size_m 0.05";
  ASSERT_EQ(testing::RunCommand(base + " --out " + (dir / "a").string(), &out), 0) << out;
  EXPECT_EQ(out.find("no label image"), std::string::npos) << out;
  ASSERT_EQ(testing::RunCommand(base + " --frames_without_labels error --quiet --out " + (dir / "b").string(), &out), 0)
      << out;
  EXPECT_EQ(ReadFileToString(dir / "a" / "mesh.ply").value(), ReadFileToString(dir / "b" / "mesh.ply").value());
  EXPECT_EQ(RunJson(dir / "a")["results"]["frames_without_labels"], 0);
  auto mesh = io::ReadPly(dir / "a" / "mesh.ply");
  ASSERT_TRUE(mesh.ok());
  EXPECT_FALSE(mesh->has_instances());  // no manifest announcing instances/: the generator's are not fused
}

}  // namespace
}  // namespace semslam

namespace semslam {
namespace {

// A detection-style folder (manifest announcing instances/) whose instance ids are frame-local:
// fuse_tsdf associates them into map-wide ids, so the mesh's instances partition the surface as
// with ids that are the same in every frame.
void WriteInstanceFolder(const fs::path& data, const fs::path& out, bool permute) {
  auto truth = io::SegmentationFolderReader::Open(data);
  ASSERT_TRUE(truth.ok()) << truth.status().ToString();
  io::SegmentationManifest m;
  m.model = "synth_detections";
  m.task = "detection";
  m.labels = true;
  m.instances = true;
  m.indoor_ids = true;
  auto writer = io::SegmentationFolderWriter::Create(out, m, IndoorLabelSet());
  ASSERT_TRUE(writer.ok()) << writer.status().ToString();
  for (const auto& e : fs::directory_iterator(data / "labels")) {
    const std::string name = e.path().stem().string();
    auto labels = truth->ReadLabels(name);
    auto inst = truth->ReadInstances(name);
    ASSERT_TRUE(labels.ok() && inst.ok());
    if (permute) {  // local id = rank of the object among this frame's objects, largest id first
      std::set<uint16_t> ids(inst->buffer().begin(), inst->buffer().end());
      ids.erase(0);
      std::map<uint16_t, uint16_t> local;
      uint16_t next = 1;
      for (auto it = ids.rbegin(); it != ids.rend(); ++it) local[*it] = next++;
      for (uint16_t& v : inst->buffer())
        if (v != 0) v = local[v];
    }
    ASSERT_TRUE(writer->WriteLabels(name, *labels).ok());
    ASSERT_TRUE(writer->WriteInstances(name, *inst).ok());
  }
}

TEST(FuseTsdfLabels, FrameLocalInstancesFuseIntoMapWideIds) {
  const fs::path dir = testing::ScratchDir();
  std::string log;
  ASSERT_EQ(testing::RunCommand(Bin("dataset") + " synth --out " + (dir / "data").string() +
                                    " --frames 10 --width 160 --height 120 --no_progress --quiet",
                                &log),
            0)
      << log;
  WriteInstanceFolder(dir / "data", dir / "same", false);
  WriteInstanceFolder(dir / "data", dir / "local", true);
  for (const char* name : {"same", "local"})
    ASSERT_EQ(testing::RunCommand(Bin("fuse_tsdf") + " --dataset " + (dir / "data").string() + " --labels " +
                                      (dir / name).string() + " --voxel_size_m 0.05 --quiet --out " +
                                      (dir / (std::string(name) + "_out")).string(),
                                  &log),
              0)
        << log;
  auto a = io::ReadPly(dir / "same_out" / "mesh.ply");
  auto b = io::ReadPly(dir / "local_out" / "mesh.ply");
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_TRUE(a->has_instances() && b->has_instances());
  ASSERT_EQ(a->num_vertices(), b->num_vertices());  // same geometry
  // Each instance of one mesh is (almost entirely) one instance of the other.
  std::map<uint32_t, std::map<uint32_t, size_t>> pairs;
  size_t with_id = 0;
  for (size_t i = 0; i < a->num_vertices(); ++i) {
    if (a->instances[i] == 0) continue;
    ++with_id;
    ++pairs[a->instances[i]][b->instances[i]];
  }
  EXPECT_GT(with_id, a->num_vertices() / 10);
  size_t agree = 0;
  for (const auto& [id, counts] : pairs) {
    size_t best = 0;
    for (const auto& [other, n] : counts) best = std::max(best, n);
    agree += best;
  }
  EXPECT_GT(agree, with_id * 95 / 100);
  EXPECT_GT(RunJson(dir / "local_out")["results"]["instances"].get<int>(), 2);
}

}  // namespace
}  // namespace semslam
