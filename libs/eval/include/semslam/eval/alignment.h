// Alignment of an estimated trajectory to the ground truth before computing ATE.
//   none    identity
//   se3     rotation + translation, Horn / Umeyama without scale (= TUM evaluate_ate.py `align`)
//   sim3    rotation + translation + scale, Umeyama 1991 (= evo `--align --correct_scale`)
//   scale   scale only: Umeyama's scale applied alone (= evo `--correct_scale` without --align)
//   posyaw  4-DoF: translation + rotation about the gravity axis z (for VIO, where roll and pitch
//           are observable); closed-form least squares
//   origin  the first associated estimate pose moved onto the first GT pose (SE(3))
// The transform is estimated on the first N pairs or on a time window, and applied to all.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "semslam/core/alignment.h"
#include "semslam/core/rigid3.h"
#include "semslam/core/status.h"

namespace semslam::eval {

enum class AlignmentMethod { kNone, kSe3, kSim3, kScale, kPosYaw, kOrigin };
const char* AlignmentMethodName(AlignmentMethod m);
Expected<AlignmentMethod> ParseAlignmentMethod(const std::string& name);
// Minimum number of pairs the method needs (se3/sim3: 3, posyaw/scale: 2, none/origin: 1).
size_t MinPairsFor(AlignmentMethod m);

struct AlignmentOptions {
  AlignmentMethod method = AlignmentMethod::kSe3;
  // Estimate the alignment on the first n_to_align pairs only (0 = all pairs).
  size_t n_to_align = 0;
  // Or on the pairs whose GT stamp lies in [gt_start + t_start_s, gt_start + t_end_s] (seconds
  // relative to the first paired GT stamp). Combined with n_to_align: the first N in the window.
  std::optional<double> align_t_start_s;
  std::optional<double> align_t_end_s;
  Status Check() const;
};

struct AlignmentResult {
  AlignmentMethod method = AlignmentMethod::kNone;
  Sim3d gt_from_est;      // maps estimate positions into the GT frame: p_gt ~ gt_from_est * p_est
  size_t pairs_used = 0;  // pairs the transform was estimated on
  double scale() const { return gt_from_est.scale; }
};

// SE(3) and Sim(3) use semslam::UmeyamaAlignment (core/alignment.h).
// 4-DoF (yaw about z + translation) least squares; fails on fewer than 2 points or when the
// horizontal spread is zero.
Expected<Sim3d> PosYawAlignment(const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& y);

// Aligns estimate poses to GT poses (same length, paired by index; `gt_t_ns` for the window).
Expected<AlignmentResult> AlignTrajectories(const std::vector<Rigid3d>& gt, const std::vector<Rigid3d>& est,
                                            const std::vector<int64_t>& gt_t_ns, const AlignmentOptions& options);

// How far the estimate's z axis is from the GT's: the angle in degrees between R z and z for the
// rotation R of the best-fit Sim(3) (Umeyama) of the estimate positions onto the GT positions
// (same length, paired by index). posyaw assumes both z axes are gravity, so a tilt of more than a
// few degrees means it is the wrong alignment. Fails when the Sim(3) is undetermined (fewer than 3
// pairs, coincident or collinear positions).
Expected<double> VerticalTiltDeg(const std::vector<Rigid3d>& gt, const std::vector<Rigid3d>& est);

// Applies the alignment: every pose becomes gt_from_est.TransformPose(pose).
std::vector<Rigid3d> ApplyAlignment(const Sim3d& gt_from_est, const std::vector<Rigid3d>& est);

}  // namespace semslam::eval
