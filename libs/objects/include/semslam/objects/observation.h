// Object observations of one frame (issue 19 item 1): every instance id > 0 of an instance image
// whose majority class is an object class becomes an ObjectObservation: its masked depth pixels
// back-projected with the camera, cleaned by PCL's StatisticalOutlierRemoval, thinned by PCL's
// VoxelGrid and moved to the world frame by the frame's pose. docs/tools/map_objects.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "semslam/core/box3.h"
#include "semslam/core/camera.h"
#include "semslam/core/image.h"
#include "semslam/core/rigid3.h"
#include "semslam/core/status.h"
#include "semslam/objects/box_fit.h"

namespace semslam::objects {

struct ObservationOptions {
  double voxel_size_m = 0.005;  // VoxelGrid leaf (0: no downsampling)
  int outlier_neighbors = 20;   // StatisticalOutlierRemoval mean-K (0: no outlier removal)
  double outlier_stddev = 2.0;  // ... and its standard-deviation multiplier
  size_t min_points = 50;       // instances with fewer points (after filtering) are dropped
  size_t min_pixels = 30;       // instances with fewer valid depth pixels are dropped before filtering
  Status Check() const;
};

struct ObjectObservation {
  uint16_t instance = 0;  // the frame's instance id
  uint16_t label = 0;     // majority class of the instance's pixels (labels image)
  double score = 1.0;     // detector score or mean confidence in [0, 1]
  size_t pixels = 0;      // valid depth pixels of the mask
  std::vector<Eigen::Vector3f> points;  // world frame, filtered
  // Horizontal directions of the normals of the mask's vertical surfaces (box_fit.h): per pixel
  // whose right and lower neighbours are of the same instance with depth within 5 cm + 2 %, the
  // normal of the two back-projected differences, in the world frame, when within 0.2 of horizontal.
  YawVotes yaw_votes;
  OrientedBox3 box;                     // FitGravityAlignedBox(points, {}, &yaw_votes)
};

// One frame's observations, by increasing instance id. depth: metres, 0 = invalid (already
// filtered, e.g. by mapping::FilterDepth); instances and labels have depth's size; confidence
// (optional, null) gives the score as the mean over the instance's pixels unless `scores` has
// the instance (detector scores: scores[instance], < 0 = none). is_object[label] says which
// classes are objects (labels beyond its size are not).
Expected<std::vector<ObjectObservation>> ExtractObservations(
    const float* depth, const LabelImage& instances, const LabelImage& labels, const ConfidenceImage* confidence,
    const std::vector<double>& scores, const Camera& camera, const Rigid3d& world_from_cam,
    const std::vector<bool>& is_object, const ObservationOptions& options);

// PCL VoxelGrid (centroid per occupied leaf) of a cloud; leaf <= 0 returns the cloud unchanged.
std::vector<Eigen::Vector3f> VoxelDownsample(const std::vector<Eigen::Vector3f>& points, double leaf_m);

}  // namespace semslam::objects
