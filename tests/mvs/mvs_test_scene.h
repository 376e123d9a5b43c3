// Shared fixture of the mvs tests: a small terrain survey (160x120 nadir camera at 60 m over
// hills), its poses and exact rendered depth, built once per test binary.
#pragma once

#include <vector>

#include "semslam/core/image.h"
#include "semslam/mvs/mvs_image.h"
#include "semslam/synth/synth.h"

namespace semslam::mvs::mvs_test {

struct TerrainViews {
  synth::SynthSetup setup;
  std::vector<MvsImage> images;    // one per frame stamp
  std::vector<DepthImage> depth;   // exact z-depth per frame
};

// 16 frames at 1 Hz along the first survey line (6 m apart), rendered at 160x120.
const TerrainViews& SmallTerrainSurvey();

}  // namespace semslam::mvs::mvs_test
