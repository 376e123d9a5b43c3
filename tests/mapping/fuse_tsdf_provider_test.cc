// mapping::FuseTsdfOptions::label_provider (the semantic_map tool's in-process labels): the same
// labels given in process fuse into the same mesh as a segmentation folder holding them, whether
// they are produced in the prefetch thread (overlapping the integration) or in the integrating
// thread; a frame the provider leaves unlabelled follows frames_without_labels.
#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "semslam/core/file_util.h"
#include "semslam/core/label_set.h"
#include "semslam/io/segmentation_folder.h"
#include "semslam/mapping/fuse_tsdf.h"
#include "test_paths.h"

namespace semslam {
namespace {
namespace fs = std::filesystem;

// The generator's dataset (8 frames, 160x120) and a folder with its labels of the even frames
// (what `segment --stride 2` leaves).
void ProviderMakeDataset(const fs::path& dir) {
  std::string log;
  ASSERT_EQ(testing::RunCommand((testing::BinDir() / "dataset").string() + " synth --out " + (dir / "data").string() +
                                    " --frames 8 --width 160 --height 120 --no_progress --quiet",
                                &log),
            0)
      << log;
  auto truth = io::SegmentationFolderReader::Open(dir / "data");
  ASSERT_TRUE(truth.ok()) << truth.status().ToString();
  io::SegmentationManifest m;
  m.model = "synth_labels";
  m.indoor_ids = true;
  auto writer = io::SegmentationFolderWriter::Create(dir / "seg", m, IndoorLabelSet());
  ASSERT_TRUE(writer.ok()) << writer.status().ToString();
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir / "data" / "labels")) names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  ASSERT_EQ(names.size(), 8u);
  for (size_t i = 0; i < names.size(); i += 2) {
    auto labels = truth->ReadLabels(names[i]);
    ASSERT_TRUE(labels.ok()) << labels.status().ToString();
    ASSERT_TRUE(writer->WriteLabels(names[i], *labels).ok());
  }
}

mapping::FuseTsdfOptions ProviderBaseOptions(const fs::path& dir, const std::string& out) {
  mapping::FuseTsdfOptions o;
  o.dataset = dir / "data";
  o.out_dir = dir / out;
  o.voxel_size_m = 0.05;
  o.progress = SilentProgress();
  return o;
}

// A provider giving the generator's labels of the even frames (none for the odd ones); records
// the frame indices it was called with, in order.
struct ProviderFromTruth {
  io::SegmentationFolderReader truth;
  std::vector<size_t> calls;
  Status operator()(size_t index, const RgbdFrame& frame, LabelImage* labels, ConfidenceImage* confidence) {
    calls.push_back(index);
    if (index % 2 != 0) return Status::Ok();
    SEMSLAM_ASSIGN_OR_RETURN(*labels, truth.ReadLabels(frame.name));
    *confidence = ConfidenceImage();
    return Status::Ok();
  }
};

TEST(FuseTsdfLabelProvider, InProcessLabelsFuseAsTheFolderInEitherThread) {
  const fs::path dir = testing::ScratchDir();
  ProviderMakeDataset(dir);
  mapping::FuseTsdfOptions folder = ProviderBaseOptions(dir, "folder");
  folder.labels_dir = dir / "seg";
  folder.prefetch_frames = 0;
  auto a = mapping::RunFuseTsdf(folder);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(a->frames_without_labels, 4u);
  const std::string reference = ReadFileToString(dir / "folder" / "mesh.ply").value();

  for (int prefetch : {0, 1, 3}) {
    SCOPED_TRACE(prefetch);
    auto truth = io::SegmentationFolderReader::Open(dir / "data");
    ASSERT_TRUE(truth.ok());
    auto provider = std::make_shared<ProviderFromTruth>(ProviderFromTruth{*truth, {}});
    const std::string out = "provider_" + std::to_string(prefetch);
    mapping::FuseTsdfOptions o = ProviderBaseOptions(dir, out);
    o.prefetch_frames = prefetch;
    o.label_provider = [provider](size_t i, const RgbdFrame& f, LabelImage* l, ConfidenceImage* c) {
      return (*provider)(i, f, l, c);
    };
    auto b = mapping::RunFuseTsdf(o);
    ASSERT_TRUE(b.ok()) << b.status().ToString();
    EXPECT_EQ(b->frames_fused, 8u);
    EXPECT_EQ(b->frames_without_labels, 4u);
    EXPECT_EQ(b->label_source, "argmax");
    EXPECT_EQ(b->Timing("labels").count, 8u);
    EXPECT_EQ(provider->calls, (std::vector<size_t>{0, 1, 2, 3, 4, 5, 6, 7}));
    EXPECT_EQ(ReadFileToString(dir / out / "mesh.ply").value(), reference);  // byte-identical
  }
}

TEST(FuseTsdfLabelProvider, MissingAndMisSizedLabelsAreReported) {
  const fs::path dir = testing::ScratchDir();
  ProviderMakeDataset(dir);
  auto truth = io::SegmentationFolderReader::Open(dir / "data");
  ASSERT_TRUE(truth.ok());
  auto provider = std::make_shared<ProviderFromTruth>(ProviderFromTruth{*truth, {}});
  auto call = [provider](size_t i, const RgbdFrame& f, LabelImage* l, ConfidenceImage* c) {
    return (*provider)(i, f, l, c);
  };
  // error: the first frame without labels is named.
  mapping::FuseTsdfOptions o = ProviderBaseOptions(dir, "error");
  o.label_provider = call;
  o.frames_without_labels = "error";
  auto e = mapping::RunFuseTsdf(o);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.status().message().find("gave no labels"), std::string::npos) << e.status().ToString();
  // skip: only the labelled frames are fused.
  o = ProviderBaseOptions(dir, "skip");
  o.label_provider = call;
  o.frames_without_labels = "skip";
  auto s = mapping::RunFuseTsdf(o);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->frames_fused, 4u);
  // Labels of another size than the depth image: an error naming the frame and both sizes.
  o = ProviderBaseOptions(dir, "size");
  o.label_provider = [](size_t, const RgbdFrame& f, LabelImage* l, ConfidenceImage*) {
    *l = LabelImage(80, 60, 1, 0);
    return Status::Ok();
  };
  auto z = mapping::RunFuseTsdf(o);
  ASSERT_FALSE(z.ok());
  EXPECT_NE(z.status().message().find("label image 80x60 is not the depth image's size 160x120"), std::string::npos)
      << z.status().ToString();
  // A provider and a folder at once: refused before anything is read.
  o = ProviderBaseOptions(dir, "both");
  o.label_provider = call;
  o.labels_dir = dir / "seg";
  EXPECT_FALSE(o.Check().ok());
}

}  // namespace
}  // namespace semslam
