// The segmentation folder: what `segment` writes and `fuse_tsdf`, `vio_run` (and anyone else)
// read. One writer and one reader, so the layout and its encodings are defined once
// (docs/formats.md, "Segmentation folder"):
//   labels/<frame>.png         16-bit class ids (ids of labels.csv)
//   confidence/<frame>.png     16-bit, EncodeProbability(p) = round(clamp(p, 0, 1) * 65535)
//   topk/<frame>.ids.png       16-bit, W x (K*H): K planes stacked vertically, plane r (rows r*H ..
//                              r*H+H-1) = the (r+1)-th most probable class (the model's ids)
//   topk/<frame>.probs.png     matching probabilities, EncodeProbability, same layout
//   instances/<frame>.png      16-bit instance ids (detection index + 1, 0 = none)
//   detections.json            detection models: boxes per frame (with a label map also labels/
//                              and confidence/: the detections rasterized, manifest "labels")
//   labels.csv                 the label set of labels/ ("id,name,r,g,b")
//   segmentation.json          the manifest: properties consumers need (SegmentationManifest)
// <frame> is the frame name (RgbdFrame::name or an image file's stem). Writes are atomic.
// Folders without segmentation.json (older `segment`, the synth generator's labels/) still read:
// the reader infers the manifest from the files (SegmentationFolderReader::Open).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "semslam/core/image.h"
#include "semslam/core/label_set.h"
#include "semslam/core/status.h"

namespace semslam::io {

inline constexpr const char* kSegmentationManifestFile = "segmentation.json";

// The folder's properties, written by the writer as segmentation.json.
struct SegmentationManifest {
  std::string model;                  // the model's name ("" when unknown: a folder without manifest)
  std::string task = "segmentation";  // "segmentation" (labels/) or "detection" (detections.json)
  // labels/ and labels.csv hold semslam::indoor ids (`segment --indoor`: network classes mapped
  // and structure classes merged). topk/ always holds the model's ids, so with indoor_ids its ids
  // are not the ids of labels.csv.
  bool indoor_ids = false;
  int topk = 0;             // K of topk/ (0: no topk/)
  bool confidence = false;  // confidence/ is written
  bool instances = false;   // instances/ is written
  // task "detection": labels/, confidence/ (when `confidence`) and labels.csv hold the detections
  // rasterized per pixel (segment with a detection model and a label map; docs/labels.md). A
  // segmentation always has labels/; its segmentation.json has no "labels" key.
  bool labels = false;

  bool has_labels() const { return task == "segmentation" || labels; }

  bool topk_ids_are_label_ids() const { return topk > 0 && !indoor_ids; }
  Status Check() const;
};

// Probability <-> 16-bit value of confidence/ and topk/*.probs.png.
uint16_t EncodeProbability(float p);  // round(clamp(p, 0, 1) * 65535)
float DecodeProbability(uint16_t v);  // v / 65535

// The top-k images of one frame as K-channel images (channel r = the (r+1)-th most probable).
struct TopkImages {
  Image<uint16_t> ids;
  Image<float> probs;
  int k() const { return ids.channels(); }
};

// detections.json.
struct SegmentationDetection {
  int class_id = 0;  // the model's class index
  std::string class_name;
  std::optional<int> indoor_id;  // when the model maps into the indoor label set
  double score = 0;
  double box[4] = {0, 0, 0, 0};  // x0, y0, x1, y1 in colour-frame pixels (corners)
  int64_t instance = 0;          // value of this box's pixels in instances/<frame>.png
  // Object co-occurrence CRF result (segment --object_crf), when run.
  std::optional<int> crf_class_id;
  std::string crf_class_name;
  double crf_probability = 0;
};
struct SegmentationFrameDetections {
  std::string key;  // the frame's stamp in seconds (6 decimals), or its name without stamps
  std::string name;
  std::optional<int64_t> t_ns;
  std::vector<SegmentationDetection> detections;
};
struct SegmentationDetections {
  std::string model;
  std::vector<std::string> classes;
  std::vector<int> indoor_ids;  // per class (empty: the model has no indoor mapping)
  std::string box_format = "x0, y0, x1, y1 in colour-frame pixels (corners)";
  std::vector<SegmentationFrameDetections> frames;  // written as an object keyed by `key`
};

class SegmentationFolderWriter {
 public:
  // Creates root and the folders the manifest announces (labels/, confidence/, topk/ for
  // segmentation or detection with manifest.labels; instances/ when manifest.instances), writes
  // labels.csv (with labels/) and segmentation.json.
  static Expected<SegmentationFolderWriter> Create(const std::filesystem::path& root,
                                                   const SegmentationManifest& manifest, const LabelSet& label_set);

  const std::filesystem::path& root() const { return root_; }
  const SegmentationManifest& manifest() const { return manifest_; }

  Status WriteLabels(const std::string& frame, const LabelImage& labels) const;
  Status WriteConfidence(const std::string& frame, const ConfidenceImage& confidence) const;
  // ids and probs: K = manifest().topk channels of the same size.
  Status WriteTopk(const std::string& frame, const Image<uint16_t>& ids, const Image<float>& probs) const;
  Status WriteInstances(const std::string& frame, const LabelImage& instances) const;
  Status WriteDetections(const SegmentationDetections& detections) const;

 private:
  std::filesystem::path root_;
  SegmentationManifest manifest_;
};

class SegmentationFolderReader {
 public:
  // Reads segmentation.json, or, without it, infers the manifest from the files: task from
  // detections.json, confidence/instances from their folders, topk K from the first frame's
  // stacked images, indoor_ids when labels.csv is IndoorLabelSet() and (with topk/) the first
  // top-k frame's plane 0 disagrees with its labels/ on most labelled pixels (an argmax of the
  // model's ids would equal it). Errors: root is no folder; segmentation.json malformed.
  static Expected<SegmentationFolderReader> Open(const std::filesystem::path& root);

  const std::filesystem::path& root() const { return root_; }
  const SegmentationManifest& manifest() const { return manifest_; }
  bool has_manifest() const { return has_manifest_; }
  std::filesystem::path manifest_path() const { return root_ / kSegmentationManifestFile; }
  bool has_labels() const;      // labels/ exists
  bool has_confidence() const;  // confidence/ exists
  bool has_topk() const;        // topk/ exists
  bool has_label_set() const;   // labels.csv exists
  // labels.csv; NotFound when absent.
  Expected<LabelSet> ReadLabelSet() const;

  std::filesystem::path LabelsPath(const std::string& frame) const;
  std::filesystem::path ConfidencePath(const std::string& frame) const;
  std::filesystem::path TopkIdsPath(const std::string& frame) const;
  std::filesystem::path TopkProbsPath(const std::string& frame) const;
  std::filesystem::path InstancesPath(const std::string& frame) const;
  std::filesystem::path DetectionsPath() const { return root_ / "detections.json"; }
  bool HasLabelsFor(const std::string& frame) const;

  // Reads one frame's image. With width and height > 0 the image must have that size (errors name
  // the file, its size and the expected one; `what` names what the size is of, e.g. "the depth
  // image of frame 'x'").
  Expected<LabelImage> ReadLabels(const std::string& frame, int width = 0, int height = 0,
                                  const std::string& what = "") const;
  Expected<ConfidenceImage> ReadConfidence(const std::string& frame, int width = 0, int height = 0,
                                           const std::string& what = "") const;
  Expected<LabelImage> ReadInstances(const std::string& frame, int width = 0, int height = 0,
                                     const std::string& what = "") const;
  // The stacked planes of a width x height frame: the id image must be width x (K*height), the
  // probabilities the same size (K = manifest().topk when the manifest gives it).
  Expected<TopkImages> ReadTopk(const std::string& frame, int width, int height, const std::string& what = "") const;
  Expected<SegmentationDetections> ReadDetections() const;

 private:
  std::filesystem::path root_;
  SegmentationManifest manifest_;
  bool has_manifest_ = false;
};

}  // namespace semslam::io
