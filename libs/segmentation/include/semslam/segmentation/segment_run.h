// RunSegment: the `segment` tool as a library call. Runs one model over a folder of images or a
// dataset's colour frames and writes a segmentation folder through io::SegmentationFolderWriter
// (io/segmentation_folder.h, docs/formats.md; read it with io::SegmentationFolderReader) and
// (docs/tools/segment.md):
//   OUT/segmentation.json       the folder's manifest (model, task, indoor ids?, top-k K, ...)
//   OUT/labels/<name>.png       16-bit class ids (the model's label set; indoor ids with `indoor`).
//                               Detection models with a label map: the detections rasterized in
//                               indoor ids (RasterizeDetections: instance masks from depth, else
//                               boxes; structure classes with `indoor`), at the depth's size
//   OUT/confidence/<name>.png   16-bit, round(max softmax probability * 65535) (detections: score)
//   OUT/topk/<name>.ids.png     16-bit, k planes stacked vertically (W x kH), most probable first
//   OUT/topk/<name>.probs.png   16-bit, matching probabilities * 65535   (only with topk > 0)
//   OUT/overlay/<name>.jpg      colour overlay for inspection             (only with overlay)
//   OUT/labels.csv              the label set of OUT/labels
//   OUT/detections.json         detection models: boxes per frame, keyed by frame stamp
//   OUT/instances/<name>.png    detection models with depth: 16-bit instance ids (detection index + 1)
// <name> is RgbdFrame::name (the colour file's stem) or the image file's stem.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>


#include "semslam/core/frame.h"
#include "semslam/core/label_set.h"
#include "semslam/core/progress.h"
#include "semslam/core/skipped_frame.h"
#include "semslam/core/status.h"
#include "semslam/core/timer.h"
#include "semslam/segmentation/indoor_merge.h"
#include "semslam/segmentation/model.h"
#include "semslam/segmentation/refinement.h"
#include "semslam/segmentation/structure_labeller.h"

namespace semslam::segmentation {

struct SegmentRunOptions {
  std::filesystem::path images_dir;    // either a folder of images ...
  std::filesystem::path dataset;       // ... or a dataset (datasets::OpenDataset, any layout)
  std::string dataset_layout = "auto";
  bool skip_bad_frames = false;        // dataset: leave out frames whose files are bad (datasets::OpenOptions)
  std::filesystem::path model_config;  // configs/models/*.yaml
  std::filesystem::path models_root;   // empty = DefaultModelsRoot()
  std::filesystem::path out;

  int stride = 1;                      // every n-th frame
  std::filesystem::path keyframes;     // optional: frames to run on (names, indices or stamps in s, one per line)
  size_t max_frames = 0;               // 0 = all selected frames

  bool indoor = false;                 // write indoor ids: network classes mapped + structure classes from depth
  std::string gravity = "auto";        // auto (dataset gravity / IMU / estimate) | dataset | imu | planes
  int topk = 0;                        // also write the k most probable classes per pixel
  bool overlay = false;
  bool confidence = true;
  bool instance_masks = true;          // detection models on a dataset with depth
  bool temporal_refinement = false;    // needs depth and poses (ground truth) of consecutive frames
  bool object_crf = false;             // detection models: co-occurrence CRF over each frame's detections
  std::filesystem::path cooccurrence;  // CSV of class co-occurrence counts for object_crf (empty = built in)

  BackendOptions backend;              // threads (0 = OpenCV default), fast path
  StructureOptions structure;
  MergeOptions merge;
  InstanceMaskOptions instances;
  TemporalOptions temporal;
  ObjectCrfOptions crf;
  ProgressCallback progress;           // null = LogProgress()

  Status Check() const;
};

struct SegmentRunSummary {
  std::string model_name;
  std::string task;
  std::string source;                  // "images" or the dataset layout
  size_t frames = 0;
  size_t detections = 0;
  std::vector<std::string> stages;     // timing stages in order
  std::vector<TimingSummary> timings;  // per stage, ms per frame
  std::string gravity_source;          // what --indoor used (dataset, imu, planes, none)
  std::vector<std::string> warnings;
  std::vector<SkippedFrame> skipped_frames;  // skip_bad_frames: the frames left out
};

Expected<SegmentRunSummary> RunSegment(const SegmentRunOptions& options);

// segment's per-frame labels in process, for a caller that fuses them as they come (the
// semantic_map tool, pipeline/semantic_map_tool.h): Segment(frame) gives the labels/ and
// confidence/ images RunSegment writes for that frame, confidence quantized as the folder stores
// it (io::EncodeProbability, then io::DecodeProbability), so fusing them gives what fusing
// segment's folder gives. Segmentation models only (a detector is an error naming the config);
// `topk`, `overlay` and the output folder are not used. `options.dataset` is opened for its gravity
// and imu_from_cam (--indoor); frames must come in the order segment would process them
// (temporal_refinement carries state). Not thread-safe: one caller thread.
class FrameSegmenter {
 public:
  static Expected<std::unique_ptr<FrameSegmenter>> Create(const SegmentRunOptions& options);
  ~FrameSegmenter();
  FrameSegmenter(const FrameSegmenter&) = delete;
  FrameSegmenter& operator=(const FrameSegmenter&) = delete;

  // frame: its colour (or grey) image and, with `indoor` / temporal_refinement, depth, GT pose and
  // (gravity auto / imu) IMU samples, as datasets::FrameSource::Read gives them.
  Status Segment(const RgbdFrame& frame, LabelImage* labels, ConfidenceImage* confidence);
  // The label set of the ids Segment writes (indoor with `indoor`, else the model's).
  const LabelSet& label_set() const;
  // Whether Segment reads depth / IMU samples of the frame (`indoor`, temporal_refinement, gravity).
  bool needs_depth() const;
  bool needs_imu() const;
  // Model name, frames, per-stage timings (preprocess, inference, postprocess, structure, merge,
  // temporal, frame_total: ms per segmented frame) and the gravity sources so far.
  SegmentRunSummary Summary() const;

 private:
  struct Impl;
  explicit FrameSegmenter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};


}  // namespace semslam::segmentation
