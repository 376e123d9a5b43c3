// Merging network classes with geometric structure classes into the indoor label set, instance
// masks of detections from depth, and colour overlays.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "semslam/core/image.h"
#include "semslam/core/label_set.h"
#include "semslam/core/status.h"
#include "semslam/segmentation/decoders.h"

namespace semslam::segmentation {

struct MergeOptions {
  // A network object class (mapped id not unknown) wins over a structure class when its
  // confidence is at least this; below it the structure class (if any) is taken.
  float min_object_confidence = 0.5f;
  // Confidence written for pixels labelled by the geometric labeller.
  float structure_confidence = 0.8f;
  Status Check() const;
};

// Model ids -> indoor ids through `indoor_map` (ModelConfig::indoor_map); `structure` (indoor
// ids, may be empty or of another size: resampled nearest) fills what the network leaves
// unknown. `confidence` is updated in place for structure pixels when not null.
Expected<LabelImage> MergeIndoor(const LabelImage& model_labels, const std::vector<uint16_t>& indoor_map,
                                 const LabelImage& structure, const MergeOptions& options,
                                 ConfidenceImage* confidence);

struct InstanceMaskOptions {
  double bin_m = 0.05;            // depth histogram bin
  double core_fraction = 0.5;     // the dominant depth is found in the central part of the box
  double cluster_drop = 0.15;     // the cluster grows over neighbouring bins holding >= this * peak
  size_t min_pixels = 30;         // fewer valid pixels: no mask
  Status Check() const;
};

// 16-bit instance image at the depth's resolution: pixel = index + 1 of the detection whose
// box contains it and whose dominant depth cluster it belongs to (0 = none). Boxes are in
// colour-frame pixels of size frame_width x frame_height and are scaled to the depth image.
// Nearer objects win where masks overlap.
Expected<LabelImage> InstanceMasksFromDepth(const DepthImage& depth, int frame_width, int frame_height,
                                            const std::vector<Detection>& detections,
                                            const InstanceMaskOptions& options = {});

// Per-pixel labels of one frame's detections (`segment` with a detection model writes them as
// labels/ + confidence/, so that fuse_tsdf fuses detections like a segmentation; docs/labels.md).
struct DetectionLabels {
  LabelImage labels;           // indoor ids
  ConfidenceImage confidence;  // the detection's score; structure_confidence on structure pixels; 0 elsewhere
};
// A detection's pixels are its instance mask when `instances` is given (InstanceMasksFromDepth:
// the box's pixels within its dominant depth cluster; pixel = detection index + 1; the output has
// the instance image's size), else its whole box (frame_width x frame_height output; where boxes
// overlap the higher score wins). Each pixel takes the detection's class through `indoor_map`
// (ModelConfig::indoor_map) and its score as confidence. `structure` (indoor ids, may be empty or
// of another size: resampled nearest) labels the pixels no detection covers, and those of a
// detection scoring below options.min_object_confidence (the rule MergeIndoor applies to a
// segmentation). Errors: a class id outside indoor_map, an instance id without its detection.
Expected<DetectionLabels> RasterizeDetections(const std::vector<Detection>& detections,
                                              const std::vector<uint16_t>& indoor_map, const LabelImage& instances,
                                              int frame_width, int frame_height, const LabelImage& structure,
                                              const MergeOptions& options);

// Detection overlay: `labels` blended in (ColorOverlay, may be empty), each box outlined 2 px in
// its class colour with a filled tag "class score" (score to 2 decimals) above it (inside the box
// at the top edge of the image). names / colors are indexed by Detection::class_id.
ColorImage DetectionOverlay(const ColorImage& rgb, const LabelImage& labels, const LabelSet& label_set,
                            const std::vector<Detection>& detections, const std::vector<std::string>& names,
                            const LabelSet& class_colors);

// 50 % blend of the colour image and the label colours (label 0 / unknown left untinted when
// `skip_zero`).
ColorImage ColorOverlay(const ColorImage& rgb, const LabelImage& labels, const LabelSet& label_set,
                         bool skip_zero = true);

}  // namespace semslam::segmentation
