// The segmentation-folder codec: every part round-trips through the writer and the reader; a
// folder without manifest (older segment, synth) reads with the properties inferred from its
// files; bad files are named in the error.
#include "semslam/io/segmentation_folder.h"

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "semslam/core/file_util.h"
#include "semslam/io/image_io.h"
#include "test_paths.h"
#include "test_util.h"

namespace semslam::io {
namespace {

namespace fs = std::filesystem;

constexpr int kW = 7, kH = 5;

LabelImage Labels(uint16_t offset) {
  LabelImage l(kW, kH);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) l.at(x, y) = static_cast<uint16_t>((x + 2 * y + offset) % 19);
  return l;
}

TopkImages Topk(int k) {
  TopkImages t;
  t.ids = Image<uint16_t>(kW, kH, k);
  t.probs = Image<float>(kW, kH, k);
  for (int j = 0; j < k; ++j)
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        t.ids.at(x, y, j) = static_cast<uint16_t>((x + y + 3 * j) % 21);
        t.probs.at(x, y, j) = DecodeProbability(static_cast<uint16_t>(1000 * (j + 1) + 37 * x + 11 * y));
      }
  return t;
}

SegmentationManifest SegManifest(int topk, bool indoor) {
  SegmentationManifest m;
  m.model = "espnetv2_voc";
  m.indoor_ids = indoor;
  m.topk = topk;
  m.confidence = true;
  return m;
}

TEST(SegmentationFolder, ProbabilityEncodingIsRoundTimes65535) {
  EXPECT_EQ(EncodeProbability(0.f), 0);
  EXPECT_EQ(EncodeProbability(1.f), 65535);
  EXPECT_EQ(EncodeProbability(2.f), 65535);   // clamped
  EXPECT_EQ(EncodeProbability(-1.f), 0);      // clamped
  EXPECT_EQ(EncodeProbability(0.8f), 52428);  // round(0.8 * 65535) = round(52428.0)
  EXPECT_EQ(EncodeProbability(0.5f), 32768);  // round(32767.5)
  for (int v : {0, 1, 12345, 32768, 65535})
    EXPECT_EQ(EncodeProbability(DecodeProbability(static_cast<uint16_t>(v))), v);
}

TEST(SegmentationFolder, SegmentationPartsRoundTrip) {
  const fs::path dir = testing::ScratchDir() / "seg";
  LabelSet set;
  ASSERT_TRUE(set.Add({0, "background", {0, 0, 0}}).ok());
  ASSERT_TRUE(set.Add({9, "chair", {10, 20, 30}}).ok());
  auto writer = SegmentationFolderWriter::Create(dir, SegManifest(3, /*indoor=*/false), set);
  ASSERT_TRUE(writer.ok()) << writer.status().ToString();
  const LabelImage labels = Labels(1);
  ConfidenceImage conf(kW, kH, 1);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) conf.at(x, y) = DecodeProbability(static_cast<uint16_t>(100 * x + 7 * y));
  const TopkImages topk = Topk(3);
  ASSERT_TRUE(writer->WriteLabels("f0", labels).ok());
  ASSERT_TRUE(writer->WriteConfidence("f0", conf).ok());
  ASSERT_TRUE(writer->WriteTopk("f0", topk.ids, topk.probs).ok());
  // The stacked layout on disk: W x (K*H), plane r in rows r*H .. r*H+H-1.
  auto raw_ids = ReadLabelPng(dir / "topk" / "f0.ids.png");
  ASSERT_TRUE(raw_ids.ok());
  EXPECT_EQ(raw_ids->width(), kW);
  EXPECT_EQ(raw_ids->height(), 3 * kH);
  EXPECT_EQ(raw_ids->at(4, 2 * kH + 1), topk.ids.at(4, 1, 2));
  auto raw_conf = ReadLabelPng(dir / "confidence" / "f0.png");
  ASSERT_TRUE(raw_conf.ok());
  EXPECT_EQ(raw_conf->at(3, 2), 100 * 3 + 7 * 2);

  auto reader = SegmentationFolderReader::Open(dir);
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  EXPECT_TRUE(reader->has_manifest());
  EXPECT_EQ(reader->manifest().model, "espnetv2_voc");
  EXPECT_EQ(reader->manifest().task, "segmentation");
  EXPECT_EQ(reader->manifest().topk, 3);
  EXPECT_TRUE(reader->manifest().confidence);
  EXPECT_FALSE(reader->manifest().indoor_ids);
  EXPECT_TRUE(reader->manifest().topk_ids_are_label_ids());
  EXPECT_TRUE(reader->has_labels() && reader->has_confidence() && reader->has_topk());
  auto set2 = reader->ReadLabelSet();
  ASSERT_TRUE(set2.ok());
  EXPECT_EQ(set2->ToCsv(), set.ToCsv());
  EXPECT_TRUE(reader->HasLabelsFor("f0"));
  EXPECT_FALSE(reader->HasLabelsFor("f1"));
  auto l2 = reader->ReadLabels("f0", kW, kH);
  ASSERT_TRUE(l2.ok());
  EXPECT_EQ(l2->buffer(), labels.buffer());
  auto c2 = reader->ReadConfidence("f0", kW, kH);
  ASSERT_TRUE(c2.ok());
  EXPECT_EQ(c2->buffer(), conf.buffer());  // exact: values on the 1/65535 grid
  auto t2 = reader->ReadTopk("f0", kW, kH);
  ASSERT_TRUE(t2.ok()) << t2.status().ToString();
  EXPECT_EQ(t2->k(), 3);
  EXPECT_EQ(t2->ids.buffer(), topk.ids.buffer());
  EXPECT_EQ(t2->probs.buffer(), topk.probs.buffer());
}

TEST(SegmentationFolder, IndoorManifestSaysTopkIdsAreModelIds) {
  const fs::path dir = testing::ScratchDir() / "indoor";
  ASSERT_TRUE(SegmentationFolderWriter::Create(dir, SegManifest(2, /*indoor=*/true), IndoorLabelSet()).ok());
  auto reader = SegmentationFolderReader::Open(dir);
  ASSERT_TRUE(reader.ok());
  EXPECT_TRUE(reader->manifest().indoor_ids);
  EXPECT_EQ(reader->manifest().topk, 2);
  EXPECT_FALSE(reader->manifest().topk_ids_are_label_ids());
}

TEST(SegmentationFolder, DetectionsAndInstancesRoundTrip) {
  const fs::path dir = testing::ScratchDir() / "det";
  SegmentationManifest m;
  m.model = "yolox_nano";
  m.task = "detection";
  m.instances = true;
  auto writer = SegmentationFolderWriter::Create(dir, m, LabelSet());
  ASSERT_TRUE(writer.ok()) << writer.status().ToString();
  EXPECT_FALSE(fs::exists(dir / "labels"));
  EXPECT_FALSE(fs::exists(dir / "labels.csv"));
  LabelImage inst(kW, kH, 1, 0);
  inst.at(2, 3) = 2;
  ASSERT_TRUE(writer->WriteInstances("f0", inst).ok());
  SegmentationDetections d;
  d.model = "yolox_nano";
  d.classes = {"person", "chair"};
  d.indoor_ids = {14, 5};
  SegmentationFrameDetections f;
  f.key = "1.000000";
  f.name = "f0";
  f.t_ns = 1000000000;
  SegmentationDetection a;
  a.class_id = 1;
  a.class_name = "chair";
  a.indoor_id = 5;
  a.score = 0.875f;
  a.box[0] = 1.5;
  a.box[1] = 2;
  a.box[2] = 30.25;
  a.box[3] = 40;
  a.instance = 1;
  SegmentationDetection b = a;
  b.class_id = 0;
  b.class_name = "person";
  b.indoor_id = 14;
  b.instance = 2;
  b.crf_class_id = 1;
  b.crf_class_name = "chair";
  b.crf_probability = 0.625;
  f.detections = {a, b};
  SegmentationFrameDetections g;
  g.key = "img";  // --images: keyed by name, no stamp
  g.name = "img";
  d.frames = {f, g};
  ASSERT_TRUE(writer->WriteDetections(d).ok());

  auto reader = SegmentationFolderReader::Open(dir);
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  EXPECT_EQ(reader->manifest().task, "detection");
  EXPECT_TRUE(reader->manifest().instances);
  auto i2 = reader->ReadInstances("f0", kW, kH);
  ASSERT_TRUE(i2.ok());
  EXPECT_EQ(i2->buffer(), inst.buffer());
  auto d2 = reader->ReadDetections();
  ASSERT_TRUE(d2.ok()) << d2.status().ToString();
  EXPECT_EQ(d2->model, d.model);
  EXPECT_EQ(d2->classes, d.classes);
  EXPECT_EQ(d2->indoor_ids, d.indoor_ids);
  EXPECT_EQ(d2->box_format, d.box_format);
  ASSERT_EQ(d2->frames.size(), 2u);
  const auto& f2 = d2->frames[0];  // keys sorted: "1.000000" < "img"
  EXPECT_EQ(f2.key, "1.000000");
  EXPECT_EQ(f2.name, "f0");
  EXPECT_EQ(f2.t_ns, std::optional<int64_t>(1000000000));
  ASSERT_EQ(f2.detections.size(), 2u);
  EXPECT_EQ(f2.detections[0].class_id, 1);
  EXPECT_EQ(f2.detections[0].class_name, "chair");
  EXPECT_EQ(f2.detections[0].indoor_id, std::optional<int>(5));
  EXPECT_DOUBLE_EQ(f2.detections[0].score, 0.875);
  EXPECT_DOUBLE_EQ(f2.detections[0].box[2], 30.25);
  EXPECT_EQ(f2.detections[0].instance, 1);
  EXPECT_FALSE(f2.detections[0].crf_class_id.has_value());
  EXPECT_EQ(f2.detections[1].crf_class_id, std::optional<int>(1));
  EXPECT_EQ(f2.detections[1].crf_class_name, "chair");
  EXPECT_DOUBLE_EQ(f2.detections[1].crf_probability, 0.625);
  EXPECT_EQ(d2->frames[1].key, "img");
  EXPECT_FALSE(d2->frames[1].t_ns.has_value());
  EXPECT_TRUE(d2->frames[1].detections.empty());
}

// A folder as older `segment` wrote it (no segmentation.json): properties from the files.
void WriteOldFolder(const fs::path& dir, bool indoor_merge) {
  fs::create_directories(dir / "labels");
  fs::create_directories(dir / "confidence");
  fs::create_directories(dir / "topk");
  const TopkImages topk = Topk(2);
  LabelImage labels(kW, kH);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      labels.at(x, y) = indoor_merge ? static_cast<uint16_t>(topk.ids.at(x, y, 0) + 1) : topk.ids.at(x, y, 0);
  ASSERT_TRUE(WriteLabelPng(dir / "labels" / "a.png", labels).ok());
  LabelImage ids(kW, 2 * kH), probs(kW, 2 * kH);
  for (int j = 0; j < 2; ++j)
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        ids.at(x, j * kH + y) = topk.ids.at(x, y, j);
        probs.at(x, j * kH + y) = EncodeProbability(topk.probs.at(x, y, j));
      }
  ASSERT_TRUE(WriteLabelPng(dir / "topk" / "a.ids.png", ids).ok());
  ASSERT_TRUE(WriteLabelPng(dir / "topk" / "a.probs.png", probs).ok());
  ASSERT_TRUE(IndoorLabelSet().WriteCsv(dir / "labels.csv").ok());
}

TEST(SegmentationFolder, FolderWithoutManifestReadsFromItsFiles) {
  const fs::path dir = testing::ScratchDir();
  WriteOldFolder(dir / "plain", /*indoor_merge=*/false);
  auto plain = SegmentationFolderReader::Open(dir / "plain");
  ASSERT_TRUE(plain.ok()) << plain.status().ToString();
  EXPECT_FALSE(plain->has_manifest());
  EXPECT_EQ(plain->manifest().task, "segmentation");
  EXPECT_EQ(plain->manifest().topk, 2);
  EXPECT_TRUE(plain->manifest().confidence);
  EXPECT_FALSE(plain->manifest().indoor_ids);  // top-k plane 0 is labels/: the ids of labels.csv
  EXPECT_TRUE(plain->manifest().topk_ids_are_label_ids());
  auto t = plain->ReadTopk("a", kW, kH);
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  EXPECT_EQ(t->ids.buffer(), Topk(2).ids.buffer());
  // labels/ differ from top-k plane 0 everywhere, labels.csv is the indoor set: segment --indoor.
  WriteOldFolder(dir / "merged", /*indoor_merge=*/true);
  auto merged = SegmentationFolderReader::Open(dir / "merged");
  ASSERT_TRUE(merged.ok());
  EXPECT_TRUE(merged->manifest().indoor_ids);
  EXPECT_FALSE(merged->manifest().topk_ids_are_label_ids());
  // Only labels/ and the indoor labels.csv (the synth generator's folder): indoor ids, no top-k.
  fs::remove_all(dir / "plain" / "topk");
  fs::remove_all(dir / "plain" / "confidence");
  auto synth = SegmentationFolderReader::Open(dir / "plain");
  ASSERT_TRUE(synth.ok());
  EXPECT_TRUE(synth->manifest().indoor_ids);
  EXPECT_EQ(synth->manifest().topk, 0);
  EXPECT_FALSE(synth->manifest().confidence);
  EXPECT_FALSE(synth->has_confidence());
  // A run.json beside the files is another stage's record and is never read.
  ASSERT_TRUE(AtomicWriteString(dir / "merged" / "run.json", "{ not json").ok());
  EXPECT_TRUE(SegmentationFolderReader::Open(dir / "merged").ok());
}

TEST(SegmentationFolder, BadFilesAreNamed) {
  const fs::path dir = testing::ScratchDir() / "bad";
  ASSERT_TRUE(SegmentationFolderWriter::Create(dir, SegManifest(2, false), IndoorLabelSet()).ok());
  auto reader = SegmentationFolderReader::Open(dir);
  ASSERT_TRUE(reader.ok());
  // Missing file.
  EXPECT_ERROR_AT(reader->ReadLabels("f0").status(), dir / "labels" / "f0.png", 0);
  // Wrong size.
  ASSERT_TRUE(WriteLabelPng(dir / "labels" / "f0.png", LabelImage(kW, kH + 1)).ok());
  auto l = reader->ReadLabels("f0", kW, kH, "the depth image of frame 'f0'");
  ASSERT_FALSE(l.ok());
  EXPECT_NE(l.status().message().find((dir / "labels" / "f0.png").string()), std::string::npos);
  EXPECT_NE(l.status().message().find("7x6"), std::string::npos) << l.status().message();
  EXPECT_NE(l.status().message().find("the depth image of frame 'f0' is 7x5"), std::string::npos)
      << l.status().message();
  ASSERT_TRUE(WriteLabelPng(dir / "confidence" / "f0.png", LabelImage(kW + 1, kH)).ok());
  auto c = reader->ReadConfidence("f0", kW, kH);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find((dir / "confidence" / "f0.png").string()), std::string::npos);
  // Wrong type: a colour PNG where a 16-bit single-channel image belongs.
  ASSERT_TRUE(WriteColorImage(dir / "labels" / "f1.png", ColorImage(kW, kH, 3, 0)).ok());
  auto t = reader->ReadLabels("f1");
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.status().message().find((dir / "labels" / "f1.png").string()), std::string::npos);
  EXPECT_NE(t.status().message().find("channel"), std::string::npos) << t.status().message();
  // Top-k: K planes announced by the manifest (2), file holds 3; probabilities of another size.
  LabelImage three(kW, 3 * kH);
  ASSERT_TRUE(WriteLabelPng(dir / "topk" / "f0.ids.png", three).ok());
  ASSERT_TRUE(WriteLabelPng(dir / "topk" / "f0.probs.png", three).ok());
  auto k = reader->ReadTopk("f0", kW, kH);
  ASSERT_FALSE(k.ok());
  EXPECT_NE(k.status().message().find((dir / "topk" / "f0.ids.png").string()), std::string::npos);
  EXPECT_NE(k.status().message().find("7x15"), std::string::npos) << k.status().message();
  ASSERT_TRUE(WriteLabelPng(dir / "topk" / "f0.ids.png", LabelImage(kW, 2 * kH)).ok());
  auto p = reader->ReadTopk("f0", kW, kH);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.status().message().find((dir / "topk" / "f0.probs.png").string()), std::string::npos);
  // Manifest: malformed JSON, a field of the wrong type.
  ASSERT_TRUE(AtomicWriteString(dir / "segmentation.json", "{ nope").ok());
  auto m1 = SegmentationFolderReader::Open(dir);
  ASSERT_FALSE(m1.ok());
  EXPECT_NE(m1.status().message().find((dir / "segmentation.json").string()), std::string::npos);
  ASSERT_TRUE(AtomicWriteString(dir / "segmentation.json",
                                R"({"format_version": 1, "model": "m", "task": "segmentation", "indoor_ids": "yes",)"
                                R"( "topk": 0, "confidence": true, "instances": false})")
                  .ok());
  auto m2 = SegmentationFolderReader::Open(dir);
  ASSERT_FALSE(m2.ok());
  EXPECT_NE(m2.status().message().find("indoor_ids"), std::string::npos) << m2.status().message();
  // Detections file that is not one.
  ASSERT_TRUE(AtomicWriteString(dir / "detections.json", R"({"model": 3})").ok());
  fs::remove(dir / "segmentation.json");
  auto r = SegmentationFolderReader::Open(dir);
  ASSERT_TRUE(r.ok());
  auto d = r->ReadDetections();
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.status().message().find((dir / "detections.json").string()), std::string::npos);
  // Not a folder.
  EXPECT_FALSE(SegmentationFolderReader::Open(dir / "absent").ok());
}

// segment with a detection model and a label map: labels/ (indoor ids) + confidence/ beside
// detections.json, announced by the manifest's "labels"; a segmentation's manifest has no such key.
TEST(SegmentationFolder, DetectionLabelsAreAnnouncedByTheManifest) {
  const fs::path dir = testing::ScratchDir();
  SegmentationManifest m;
  m.model = "yolox_nano_416";
  m.task = "detection";
  m.labels = true;
  m.indoor_ids = true;
  m.confidence = true;
  m.instances = true;
  auto writer = SegmentationFolderWriter::Create(dir / "det", m, IndoorLabelSet());
  ASSERT_TRUE(writer.ok()) << writer.status().ToString();
  EXPECT_TRUE(fs::is_directory(dir / "det" / "labels"));
  EXPECT_TRUE(fs::is_directory(dir / "det" / "confidence"));
  EXPECT_TRUE(fs::exists(dir / "det" / "labels.csv"));
  ASSERT_TRUE(writer->WriteLabels("f0", Labels(1)).ok());
  auto reader = SegmentationFolderReader::Open(dir / "det");
  ASSERT_TRUE(reader.ok()) << reader.status().ToString();
  EXPECT_EQ(reader->manifest().task, "detection");
  EXPECT_TRUE(reader->manifest().labels);
  EXPECT_TRUE(reader->manifest().has_labels());
  EXPECT_TRUE(reader->manifest().indoor_ids);
  auto labels = reader->ReadLabels("f0", kW, kH);
  ASSERT_TRUE(labels.ok());
  EXPECT_EQ(labels->buffer(), Labels(1).buffer());

  SegmentationManifest seg;
  seg.model = "espnet";
  ASSERT_TRUE(SegmentationFolderWriter::Create(dir / "seg", seg, IndoorLabelSet()).ok());
  auto text = ReadFileToString(dir / "seg" / kSegmentationManifestFile);
  ASSERT_TRUE(text.ok());
  EXPECT_EQ(text->find("\"labels\""), std::string::npos) << *text;
  auto seg_reader = SegmentationFolderReader::Open(dir / "seg");
  ASSERT_TRUE(seg_reader.ok());
  EXPECT_FALSE(seg_reader->manifest().labels);
  EXPECT_TRUE(seg_reader->manifest().has_labels());
}

}  // namespace
}  // namespace semslam::io
