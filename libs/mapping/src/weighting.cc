#include "semslam/mapping/weighting.h"

#include <cmath>

#include <fmt/format.h>

#include "semslam/core/check.h"

namespace semslam::mapping {

const char* WeightingModeName(WeightingMode mode) {
  return mode == WeightingMode::kConstant ? "constant" : "inverse_square_depth";
}

Expected<WeightingMode> ParseWeightingMode(const std::string& name) {
  if (name == "constant") return WeightingMode::kConstant;
  if (name == "inverse_square_depth") return WeightingMode::kInverseSquareDepth;
  return InvalidArgument(fmt::format("unknown weighting '{}' (expected constant or inverse_square_depth)", name));
}

TsdfWeighting::TsdfWeighting(WeightingMode mode, bool dropoff, float voxel_size_m, float truncation_m)
    : mode_(mode),
      dropoff_(dropoff && truncation_m > voxel_size_m),
      truncation_(truncation_m),
      dropoff_start_(-voxel_size_m),
      dropoff_span_(truncation_m - voxel_size_m),
      dropoff_slope_(dropoff_ ? 1.0f / (truncation_m - voxel_size_m) : 0.0f) {
  SEMSLAM_CHECK_MSG(voxel_size_m > 0.0f && std::isfinite(voxel_size_m), "TsdfWeighting: voxel size must be > 0");
  SEMSLAM_CHECK_MSG(truncation_m > 0.0f && std::isfinite(truncation_m), "TsdfWeighting: truncation must be > 0");
}

}  // namespace semslam::mapping
