// Support completion of object boxes (docs/tools/map_objects.md, "Support"): an object's lower part
// is often never seen (hidden behind nearer furniture, below the image, seen only from above),
// so the box of its points stops above the surface it rests on. Objects rest on a support: the
// floor (the height of the support-class pixels, e.g. the generator's "floor") or the top of
// another object below them. Every frame, columns of sample points below each object's box are
// projected into the depth image: a bin of world height is observed when the depth sees through
// the sample (free space) or sees a surface at it that is neither the support class nor the
// object's own instance. At the end, an object's box bottom is lowered to its support when no bin
// between them was observed in at least min_observed_frames frames (space never seen cannot
// contradict the object reaching its support); otherwise it is left as fitted.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "semslam/core/box3.h"
#include "semslam/core/camera.h"
#include "semslam/core/image.h"
#include "semslam/core/rigid3.h"
#include "semslam/core/status.h"

namespace semslam::objects {

struct SupportOptions {
  bool enabled = true;          // off: boxes are the boxes of the points
  double bin_m = 0.05;          // height of the evidence bins
  int min_observed_frames = 2;  // a bin observed in this many frames blocks the extension
  double max_gap_m = 3.0;       // columns reach at most this far below a box (no support height yet)
  Status Check() const;
};

// The frames in which each world-height bin (index floor(z / bin_m)) below one object was observed.
struct SupportEvidence {
  std::map<int64_t, int> observed_frames;
};

// Heights of the support-class pixels (1 cm histogram); Height() is its mode.
class SupportHeight {
 public:
  void Add(double z);
  std::optional<double> Height() const;

 private:
  std::map<int64_t, int64_t> histogram_;
};

// One frame's evidence below `box` (z up): 5 columns (the footprint centre and the points halfway
// to its corners), one sample per bin centre from the box bottom down to lowest_z. A sample in
// front of the camera and inside the image with a valid depth d (metres, 0 = none) at its pixel is
// free when d > z_cam + margin, a surface when |d - z_cam| <= margin (margin 5 cm + 2 % of
// z_cam): a surface observes the bin unless the pixel's label is a support class
// (is_support[label]) or its instance is own_instance (> 0: the object's instance in this frame).
// Each bin counts at most once per frame.
void AddSupportEvidence(const OrientedBox3& box, double lowest_z, const Camera& camera,
                        const Rigid3d& world_from_cam, const float* depth, const LabelImage& labels,
                        const LabelImage& instances, const std::vector<bool>& is_support, uint16_t own_instance,
                        const SupportOptions& options, SupportEvidence* evidence);

// The support height below `box`: the highest of floor_z (when given) and the points of `others`
// inside the box's footprint and at most one bin above its bottom (the top of what it stands on).
std::optional<double> SupportHeightBelow(const OrientedBox3& box, const std::vector<const std::vector<Eigen::Vector3f>*>& others,
                                         std::optional<double> floor_z, const SupportOptions& options);

// `box` with its bottom lowered to support_z when support_z is below it and no bin between them
// was observed in min_observed_frames frames; else `box`.
OrientedBox3 ExtendToSupport(const OrientedBox3& box, double support_z, const SupportEvidence& evidence,
                             const SupportOptions& options);

}  // namespace semslam::objects
