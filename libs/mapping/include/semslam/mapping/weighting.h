// The TSDF measurement weight: the one definition every integrator uses (nvblox's
// WeightingFunction is the model).
//
// A depth measurement d updates a voxel at signed distance sdf (metres, positive in front of the
// surface, measured along the pixel's ray) with
//
//   weight(d, sdf) = base(d) * dropoff(sdf)
//   base(d)        = 1                    (WeightingMode::kConstant: Open3D, KinectFusion)
//                  = 1 / d^2              (WeightingMode::kInverseSquareDepth: Voxblox's default)
//   dropoff(sdf)   = 1                                        for sdf >= -voxel (or drop-off off)
//                  = max(0, (truncation + sdf) / (truncation - voxel))  behind the surface
//
// The drop-off (Voxblox's) decays linearly from 1 at one voxel behind the surface to 0 at
// -truncation, which keeps thin objects from being eaten by rays that pass them; it is off when the
// truncation is not wider than a voxel. Voxels beyond -truncation are outside the band and receive
// no update at all (the integrators test that before they ask for a weight); voxels in front of the
// band (space carving) weigh base(d).
//
// Two evaluations of the same drop-off exist: Dropoff() divides by (truncation - voxel);
// DropoffByReciprocal() multiplies by the precomputed reciprocal dropoff_slope(), which is what the
// projective integrator's per-voxel loops (and their AVX2 lanes) compute. They agree to within a
// couple of float roundings (tested); each integrator keeps the evaluation it always used so that
// maps stay bit-identical.
#pragma once

#include <algorithm>
#include <string>

#include "semslam/core/status.h"

namespace semslam::mapping {

enum class WeightingMode {
  kConstant,            // every measurement weighs 1 (Open3D, KinectFusion)
  kInverseSquareDepth,  // 1 / z^2 (Voxblox's default: far measurements are noisier)
};
const char* WeightingModeName(WeightingMode mode);
Expected<WeightingMode> ParseWeightingMode(const std::string& name);  // "constant", "inverse_square_depth"

class TsdfWeighting {
 public:
  // voxel_size_m > 0, truncation_m > 0 (programmer errors otherwise: the options are checked
  // before a weighting is built).
  TsdfWeighting(WeightingMode mode, bool dropoff, float voxel_size_m, float truncation_m);

  WeightingMode mode() const { return mode_; }
  bool constant_base() const { return mode_ == WeightingMode::kConstant; }
  // Whether the drop-off is applied (asked for and truncation > voxel).
  bool dropoff() const { return dropoff_; }
  // The drop-off starts below this signed distance (-voxel size).
  float dropoff_start() const { return dropoff_start_; }
  // 1 / (truncation - voxel), 0 when the drop-off is off.
  float dropoff_slope() const { return dropoff_slope_; }
  float truncation() const { return truncation_; }

  // base(d): the weight of a measurement of depth d (metres, > 0) before the drop-off.
  float BaseWeight(float depth_m) const { return constant_base() ? 1.0f : 1.0f / (depth_m * depth_m); }

  // dropoff(sdf) in [0, 1].
  float Dropoff(float sdf) const {
    if (!dropoff_ || !(sdf < dropoff_start_)) return 1.0f;
    return std::max(0.0f, (truncation_ + sdf) / dropoff_span_);
  }
  // The same factor, multiplying by the reciprocal slope (the projective kernels' evaluation).
  float DropoffByReciprocal(float sdf) const {
    if (!dropoff_ || !(sdf < dropoff_start_)) return 1.0f;
    return std::max(0.0f, (truncation_ + sdf) * dropoff_slope_);
  }

  // weight(d, sdf).
  float Weight(float depth_m, float sdf) const { return BaseWeight(depth_m) * Dropoff(sdf); }
  // A base weight (one measurement's, or the sum of a merged ray's) times the drop-off.
  float ApplyDropoff(float base_weight, float sdf) const { return base_weight * Dropoff(sdf); }
  float ApplyDropoffByReciprocal(float base_weight, float sdf) const {
    return base_weight * DropoffByReciprocal(sdf);
  }

 private:
  WeightingMode mode_;
  bool dropoff_;
  float truncation_;
  float dropoff_start_;
  float dropoff_span_;   // truncation - voxel
  float dropoff_slope_;  // 1 / dropoff_span_ (0 when off)
};

}  // namespace semslam::mapping
