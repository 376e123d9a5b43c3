// PatchMatch multi-view stereo on the CPU (the COLMAP / ACMM scheme): every reference pixel keeps a
// plane hypothesis (depth and normal in the reference camera frame). The matching cost of a
// hypothesis in one source view is 1 - NCC over a window sampled with a step, each sample
// weighted bilaterally (distance to the centre and intensity difference to the centre pixel),
// the window warped by the plane's homography; the multi-view cost is the mean of the top_k
// lowest view costs, or of the views that see the window where fewer than top_k do (per-pixel
// view selection: occluded or mismatched views drop out; candidate
// hypotheses are scored on the pixel's current top_k views only and the winner is re-scored on all
// views, which reselects them). Pixels of
// one checkerboard colour are updated in parallel (TBB) from the other colour's hypotheses
// (propagation from 8 neighbours at distances 1 and 5), then refined by random and perturbed
// hypotheses whose range shrinks with the iterations. Initialisation: random planes within each
// pixel's depth domain (uniform in inverse depth), or a fronto-parallel plane sweep.
// Coarse to fine: with pyramid_levels > 1 the images (2x2 box averages), cameras and domain are
// halved while the reference stays at least min_level_width_px wide; the coarsest level runs the
// initialisation and `iterations`, each finer level starts every pixel from its parent's plane
// (cut by the pixel's ray, scored on all views) and runs fine_iterations of propagation and
// perturbation only (no hypotheses drawn from the whole domain), the perturbation ranges from
// 0.5^fine_first_scale. The window keeps its size in pixels at every level.
// Deterministic for a seed, whatever the number of threads.
#pragma once

#include <cstdint>
#include <vector>

#include "semslam/core/image.h"
#include "semslam/core/status.h"
#include "semslam/mvs/consistency.h"
#include "semslam/mvs/mvs_image.h"

namespace semslam::mvs {

struct PatchMatchOptions {
  int window_radius = 5;       // window (2r + 1)^2 pixels ...
  int window_step = 2;         // ... sampled every window_step pixels
  double sigma_spatial_px = 3.0;
  double sigma_color = 0.1;    // intensity units ([0, 1])
  int iterations = 4;          // each: red pixels, then black pixels
  int top_k = 2;               // views averaged per hypothesis (clamped to the source count)
  int sweep_planes = 0;        // > 0: fronto-parallel plane-sweep initialisation with this many depths
  double max_normal_angle_deg = 75.0;  // random normals within this angle of the viewing ray
  int pyramid_levels = 3;      // coarse to fine: at most this many levels (1: full resolution only) ...
  int min_level_width_px = 80;  // ... while the coarsest reference is at least this wide
  int fine_iterations = 1;     // iterations on each finer level
  int fine_first_scale = 2;    // perturbation ranges there start at 0.5^this of the coarsest level's
  bool fine_near_propagation_only = false;  // finer levels and the geometric pass: propagate from the 4
                                            // neighbours at distance 1 only (not also the 4 at 5)
  // Geometric-consistency pass (RunPatchMatchGeometric; COLMAP's geom_consistency): the cost adds
  // geom_weight * the mean forward-backward error against the neighbouring depth maps.
  double geom_weight = 0.3;          // COLMAP's geom_consistency_regularizer
  double geom_max_error = 3.0;       // error cap (COLMAP's geom_consistency_max_cost, px)
  double geom_depth_tolerance = 0.01;  // a relative depth difference of this counts as 1 px of error
  int geom_iterations = 1;           // red-black sweeps of propagation and perturbation
  int num_threads = 0;         // 0: all cores
  uint64_t seed = 1;
  Status Check() const;
};

struct PatchMatchResult {
  DepthImage depth;      // z-depth in metres (every pixel has a hypothesis)
  Image<float> normal;   // 3 channels, unit normal in the reference camera frame
  Image<float> cost;     // multi-view cost in [0, 2]
};

// Errors: no source view, a reference or source of another size than its camera, a domain of
// another size than the reference, a camera with distortion (kInvalidArgument).
Expected<PatchMatchResult> RunPatchMatch(const MvsImage& reference, const std::vector<MvsImage>& sources,
                                         const DepthDomain& domain, const PatchMatchOptions& options);

// The geometric-consistency pass (COLMAP's geom_consistency) at full resolution: every pixel starts
// from `initial`'s plane (a photometric RunPatchMatch of the same reference), then geom_iterations
// red-black sweeps of propagation and perturbation (ranges from 0.5^fine_first_scale) minimise
// photometric cost + geom_weight * mean over the `neighbours` that see the point of
// min(max(reprojection px, |relative depth difference| / geom_depth_tolerance), geom_max_error):
// the point projected into a neighbour, its depth there (bilinear where 4 pixels hold one surface,
// else nearest; 0 counts as geom_max_error) back-projected and projected into the reference. The
// result's cost is the photometric part (so the cost limit means the same as after RunPatchMatch).
// Errors: as RunPatchMatch; initial maps of another size, a neighbour without a pinhole camera or
// with a depth map of another size than its camera (kInvalidArgument).
Expected<PatchMatchResult> RunPatchMatchGeometric(const MvsImage& reference, const std::vector<MvsImage>& sources,
                                                  const DepthDomain& domain, const PatchMatchOptions& options,
                                                  const PatchMatchResult& initial,
                                                  const std::vector<PosedDepth>& neighbours);

}  // namespace semslam::mvs
