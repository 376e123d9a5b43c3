// eval_completeness's label handling run as docs/tools/eval_completeness.md shows it: label maps by
// class name (configs/label_maps/*.yaml, the one label-map format) and --skip_classes.
#include <fstream>
#include <regex>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mesh_fixtures.h"
#include "semslam/core/file_util.h"
#include "semslam/core/label_set.h"
#include "semslam/io/ply.h"
#include "test_paths.h"

namespace semslam {
namespace {

namespace fs = std::filesystem;
using semslam::testing::BinDir;
using semslam::testing::MakePlane;
using semslam::testing::RunCommand;
using semslam::testing::ScratchDir;
using semslam::testing::SourceDir;

std::string Bin(const std::string& tool) { return (BinDir() / tool).string(); }

nlohmann::json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

const char* const kVoc[] = {"background", "aeroplane", "bicycle", "bird",  "boat",        "bottle", "bus",
                            "car",        "cat",       "chair",   "cow",   "diningtable", "dog",    "horse",
                            "motorbike",  "person",    "pottedplant", "sheep", "sofa",    "train",  "tvmonitor"};

// GT: a plane labelled chair / table (indoor ids); rec: the same plane in VOC ids (chair 9,
// diningtable 11) with the VOC label set beside it as labels.csv (what fuse_tsdf writes).
void WriteVocScene(const fs::path& dir, bool with_labels_csv) {
  Mesh gt = MakePlane(4, 1.0, 0.0);
  gt.labels.assign(gt.vertices.size(), 0);
  for (size_t i = 0; i < gt.vertices.size(); ++i)
    gt.labels[i] = gt.vertices[i].x() < 0.5f ? indoor::kChair : indoor::kTable;
  Mesh rec = gt;
  for (auto& l : rec.labels) l = l == indoor::kChair ? 9 : 11;
  fs::create_directories(dir / "rec");
  ASSERT_TRUE(io::WritePly(dir / "gt.ply", gt).ok());
  ASSERT_TRUE(io::WritePly(dir / "rec" / "mesh.ply", rec).ok());
  if (!with_labels_csv) return;
  LabelSet voc;
  for (uint16_t i = 0; i < 21; ++i) ASSERT_TRUE(voc.Add(LabelInfo{i, kVoc[i], {0, 0, 0}}).ok());
  ASSERT_TRUE(voc.WriteCsv(dir / "rec" / "labels.csv").ok());
}

// The docs' example names a label map that ships.
TEST(EvalLabelsCli, DocsExampleLabelMapShips) {
  auto doc = ReadFileToString(SourceDir() / "docs" / "tools" / "eval_completeness.md");
  ASSERT_TRUE(doc.ok());
  std::smatch m;
  ASSERT_TRUE(std::regex_search(*doc, m, std::regex("--rec_label_map (\\S+)"))) << "no --rec_label_map example";
  EXPECT_EQ(m[1].str(), "configs/label_maps/voc_to_indoor.yaml");
  EXPECT_TRUE(fs::exists(SourceDir() / m[1].str())) << m[1].str();
}

TEST(EvalLabelsCli, RecLabelMapYamlByNameAsTheDocsShow) {
  const fs::path dir = ScratchDir();
  WriteVocScene(dir, true);
  std::string out;
  const std::string map = (SourceDir() / "configs" / "label_maps" / "voc_to_indoor.yaml").string();
  ASSERT_EQ(RunCommand(Bin("eval_completeness") + " --rec " + (dir / "rec" / "mesh.ply").string() + " --gt " +
                           (dir / "gt.ply").string() + " --out " + (dir / "eval").string() +
                           " --semantic on --rec_label_map " + map + " --quiet",
                       &out),
            0)
      << out;
  const nlohmann::json m = ReadJson(dir / "eval" / "metrics.json");
  ASSERT_TRUE(m.contains("semantic"));
  EXPECT_DOUBLE_EQ(m["semantic"]["miou"].get<double>(), 1.0);
  EXPECT_EQ(m["semantic"]["rec_unmapped_labels"].get<size_t>(), 0u);

  // Without the rec's labels.csv the class names are unknown: exit 2 naming it.
  WriteVocScene(dir / "bare", false);
  EXPECT_EQ(RunCommand(Bin("eval_completeness") + " --rec " + (dir / "bare" / "rec" / "mesh.ply").string() + " --gt " +
                           (dir / "bare" / "gt.ply").string() + " --out " + (dir / "bare_eval").string() +
                           " --semantic on --rec_label_map " + map + " --quiet",
                       &out),
            2)
      << out;
  EXPECT_NE(out.find("labels.csv"), std::string::npos) << out;

  // A target name outside the label set is an error naming the file and line.
  std::ofstream(dir / "bad.yaml") << "chair: chair\ndiningtable: dinner_table\n";
  EXPECT_EQ(RunCommand(Bin("eval_completeness") + " --rec " + (dir / "rec" / "mesh.ply").string() + " --gt " +
                           (dir / "gt.ply").string() + " --out " + (dir / "bad_eval").string() +
                           " --semantic on --rec_label_map " + (dir / "bad.yaml").string() + " --quiet",
                       &out),
            2)
      << out;
  EXPECT_NE(out.find("bad.yaml:2"), std::string::npos) << out;
}

TEST(EvalLabelsCli, CsvLabelMapStillReadsWithOneDeprecationLine) {
  const fs::path dir = ScratchDir();
  WriteVocScene(dir, false);
  std::ofstream(dir / "voc.csv") << "src_id,dst_id\n9,5\n11,4\n";
  std::string out;
  ASSERT_EQ(RunCommand(Bin("eval_completeness") + " --rec " + (dir / "rec" / "mesh.ply").string() + " --gt " +
                           (dir / "gt.ply").string() + " --out " + (dir / "eval").string() +
                           " --semantic on --rec_label_map " + (dir / "voc.csv").string() + " --quiet",
                       &out),
            0)
      << out;
  EXPECT_DOUBLE_EQ(ReadJson(dir / "eval" / "metrics.json")["semantic"]["miou"].get<double>(), 1.0);
  size_t lines = 0;
  for (size_t p = out.find("deprecated"); p != std::string::npos; p = out.find("deprecated", p + 1)) ++lines;
  EXPECT_EQ(lines, 1u) << out;
  EXPECT_NE(out.find("voc.csv"), std::string::npos) << out;
  EXPECT_EQ(ReadJson(dir / "eval" / "run.json")["warnings"].size(), 1u);
}

// dataset synth -> fuse_tsdf --labels (person not fused by default) -> eval_completeness: the
// person's GT is removed with one line saying so, and recorded in metrics.json.
TEST(EvalLabelsCli, SkipClassesRemovesTheSyntheticPersonWithOneLine) {
  const fs::path dir = ScratchDir();
  std::string out;
  ASSERT_EQ(RunCommand(Bin("dataset") + " synth --out " + (dir / "data").string() +
                           " --frames 8 --width 160 --height 120 --no_progress --quiet",
                       &out),
            0)
      << out;
  ASSERT_EQ(RunCommand(Bin("fuse_tsdf") + " --dataset " + (dir / "data").string() + " --labels " +
                           (dir / "data").string() + " --voxel_size_m 0.05 --quiet --out " + (dir / "fused").string(),
                       &out),
            0)
      << out;
  const std::string eval = Bin("eval_completeness") + " --rec " + (dir / "fused" / "mesh.ply").string() + " --gt " +
                           (dir / "data" / "scene_mesh.ply").string() + " --density_per_m2 400 --no_colored";
  ASSERT_EQ(RunCommand(eval + " --out " + (dir / "eval").string(), &out), 0) << out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      out, m, std::regex("eval_completeness: --skip_classes person: removed ([0-9]+) of ([0-9]+) GT vertices")))
      << out;
  const size_t removed = std::stoul(m[1].str());
  EXPECT_GT(removed, 0u);
  const nlohmann::json metrics = ReadJson(dir / "eval" / "metrics.json");
  ASSERT_TRUE(metrics.contains("skipped_classes")) << metrics.dump(1);
  EXPECT_EQ(metrics["skipped_classes"]["classes"], nlohmann::json::array({"person"}));
  EXPECT_EQ(metrics["skipped_classes"]["gt_vertices_removed"].get<size_t>(), removed);
  EXPECT_GT(metrics["skipped_classes"]["gt_faces_removed"].get<size_t>(), 0u);
  EXPECT_EQ(ReadJson(dir / "eval" / "run.json")["results"]["skipped_classes"], metrics["skipped_classes"]);

  // --skip_classes '' keeps the person: no line, no record, more GT samples.
  ASSERT_EQ(RunCommand(eval + " --skip_classes '' --out " + (dir / "all").string(), &out), 0) << out;
  EXPECT_EQ(out.find("--skip_classes"), std::string::npos) << out;
  const nlohmann::json all = ReadJson(dir / "all" / "metrics.json");
  EXPECT_FALSE(all.contains("skipped_classes"));
  EXPECT_GT(all["samples"]["gt"].get<size_t>(), metrics["samples"]["gt"].get<size_t>());
}

}  // namespace
}  // namespace semslam
