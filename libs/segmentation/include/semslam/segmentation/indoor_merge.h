// Merging network classes with geometric structure classes into the indoor label set, instance
// masks of detections from depth, and colour overlays.
#pragma once

#include <cstdint>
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

// 50 % blend of the colour image and the label colours (label 0 / unknown left untinted when
// `skip_zero`).
ColorImage ColorOverlay(const ColorImage& rgb, const LabelImage& labels, const LabelSet& label_set,
                         bool skip_zero = true);

}  // namespace semslam::segmentation
