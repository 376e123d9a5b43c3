#include "semslam/eval/alignment.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "semslam/core/alignment.h"
#include "semslam/core/trajectory.h"

namespace semslam::eval {
namespace {

std::string Count(size_t n) { return std::to_string(n); }

bool IsFinite(const Sim3d& s) {
  return std::isfinite(s.scale) && s.rotation.coeffs().allFinite() && s.translation.allFinite();
}

}  // namespace

const char* AlignmentMethodName(AlignmentMethod m) {
  switch (m) {
    case AlignmentMethod::kNone:
      return "none";
    case AlignmentMethod::kSe3:
      return "se3";
    case AlignmentMethod::kSim3:
      return "sim3";
    case AlignmentMethod::kScale:
      return "scale";
    case AlignmentMethod::kPosYaw:
      return "posyaw";
    case AlignmentMethod::kOrigin:
      return "origin";
  }
  return "?";
}

Expected<AlignmentMethod> ParseAlignmentMethod(const std::string& name) {
  for (AlignmentMethod m : {AlignmentMethod::kNone, AlignmentMethod::kSe3, AlignmentMethod::kSim3,
                            AlignmentMethod::kScale, AlignmentMethod::kPosYaw, AlignmentMethod::kOrigin}) {
    if (name == AlignmentMethodName(m)) return m;
  }
  return InvalidArgument("unknown alignment '" + name + "' (expected none, se3, sim3, scale, posyaw or origin)");
}

size_t MinPairsFor(AlignmentMethod m) {
  switch (m) {
    case AlignmentMethod::kSe3:
    case AlignmentMethod::kSim3:
      return 3;
    case AlignmentMethod::kScale:
    case AlignmentMethod::kPosYaw:
      return 2;
    default:
      return 1;
  }
}

Status AlignmentOptions::Check() const {
  if (align_t_start_s && !std::isfinite(*align_t_start_s)) return InvalidArgument("align_t_start must be finite");
  if (align_t_end_s && !std::isfinite(*align_t_end_s)) return InvalidArgument("align_t_end must be finite");
  if (align_t_start_s && align_t_end_s && *align_t_end_s <= *align_t_start_s)
    return InvalidArgument("align_t_end must be after align_t_start");
  return Status::Ok();
}

Expected<Sim3d> PosYawAlignment(const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& y) {
  const size_t n = x.size();
  if (n != y.size()) return InvalidArgument("posyaw: point sets differ in size");
  if (n < 2) return FailedPrecondition("too few pairs for posyaw alignment: need at least 2, have " + Count(n));
  Eigen::Vector3d mx = Eigen::Vector3d::Zero(), my = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  // Minimise sum |Rz(theta) xc + t - yc|^2: theta = atan2(sum xc x yc (z part), sum xc . yc (xy part)).
  double a = 0, b = 0;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d xc = x[i] - mx, yc = y[i] - my;
    a += xc.x() * yc.x() + xc.y() * yc.y();
    b += xc.x() * yc.y() - xc.y() * yc.x();
  }
  if (!(std::hypot(a, b) > 0))
    return FailedPrecondition("degenerate geometry for posyaw alignment: the positions have no horizontal spread");
  const double theta = std::atan2(b, a);
  Sim3d out;
  out.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()));
  out.translation = my - out.rotation * mx;
  return out;
}

Expected<AlignmentResult> AlignTrajectories(const std::vector<Rigid3d>& gt, const std::vector<Rigid3d>& est,
                                            const std::vector<int64_t>& gt_t_ns, const AlignmentOptions& options) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  if (gt.size() != est.size() || gt.size() != gt_t_ns.size())
    return InvalidArgument("alignment: GT and estimate pose lists differ in size");
  AlignmentResult result;
  result.method = options.method;
  std::vector<size_t> use;
  const bool windowed = options.align_t_start_s || options.align_t_end_s;
  for (size_t i = 0; i < gt.size(); ++i) {
    if (windowed) {
      const double t = NsToSeconds(gt_t_ns[i] - gt_t_ns.front());
      if (options.align_t_start_s && t < *options.align_t_start_s) continue;
      if (options.align_t_end_s && t > *options.align_t_end_s) continue;
    }
    use.push_back(i);
    if (options.n_to_align > 0 && use.size() >= options.n_to_align) break;
  }
  const size_t need = MinPairsFor(options.method);
  if (use.size() < need) {
    std::ostringstream m;
    m << "too few pairs for the requested alignment '" << AlignmentMethodName(options.method) << "': need at least "
      << need << ", have " << use.size();
    if (use.size() < gt.size()) m << " of " << gt.size() << " (restricted by --n_to_align / --align_t_start/end)";
    return FailedPrecondition(m.str());
  }
  result.pairs_used = use.size();
  std::vector<Eigen::Vector3d> x, y;
  x.reserve(use.size());
  y.reserve(use.size());
  for (size_t i : use) {
    x.push_back(est[i].translation);
    y.push_back(gt[i].translation);
  }
  switch (options.method) {
    case AlignmentMethod::kNone:
      result.gt_from_est = Sim3d::Identity();
      break;
    case AlignmentMethod::kSe3: {
      SEMSLAM_ASSIGN_OR_RETURN(result.gt_from_est, UmeyamaAlignment(x, y, false, /*require_rotation=*/false));
      break;
    }
    case AlignmentMethod::kSim3: {
      SEMSLAM_ASSIGN_OR_RETURN(result.gt_from_est, UmeyamaAlignment(x, y, true));
      break;
    }
    case AlignmentMethod::kScale: {
      if (x.size() < 3) {
        // Umeyama's scale needs the rotation: with 2 points use the ratio of centred spreads.
        const double sx = (x[1] - x[0]).norm(), sy = (y[1] - y[0]).norm();
        if (!(sx > 1e-12)) return FailedPrecondition("degenerate geometry for scale alignment: positions coincide");
        result.gt_from_est = Sim3d(sy / sx, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero());
      } else {
        SEMSLAM_ASSIGN_OR_RETURN(const Sim3d sim, UmeyamaAlignment(x, y, true, /*require_rotation=*/false));
        result.gt_from_est = Sim3d(sim.scale, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero());
      }
      break;
    }
    case AlignmentMethod::kPosYaw: {
      SEMSLAM_ASSIGN_OR_RETURN(result.gt_from_est, PosYawAlignment(x, y));
      break;
    }
    case AlignmentMethod::kOrigin: {
      const size_t i = use.front();
      result.gt_from_est = Sim3d(gt[i] * est[i].Inverse());
      break;
    }
  }
  // Positions near the double range overflow the centroids and covariances: a NaN or infinite
  // transform would turn every metric into NaN.
  if (!IsFinite(result.gt_from_est)) {
    std::ostringstream m;
    m.precision(6);
    m << "the '" << AlignmentMethodName(options.method) << "' alignment is not finite (scale " << result.gt_from_est.scale
      << ", translation " << result.gt_from_est.translation.transpose()
      << "): the positions are too large to align in double precision";
    return FailedPrecondition(m.str());
  }
  return result;
}

Expected<double> VerticalTiltDeg(const std::vector<Rigid3d>& gt, const std::vector<Rigid3d>& est) {
  if (gt.size() != est.size()) return InvalidArgument("tilt: GT and estimate pose lists differ in size");
  std::vector<Eigen::Vector3d> x, y;
  x.reserve(est.size());
  y.reserve(gt.size());
  for (size_t i = 0; i < gt.size(); ++i) {
    x.push_back(est[i].translation);
    y.push_back(gt[i].translation);
  }
  SEMSLAM_ASSIGN_OR_RETURN(const Sim3d sim, UmeyamaAlignment(x, y, true));
  const Eigen::Vector3d z = sim.rotation * Eigen::Vector3d::UnitZ();
  const double c = std::clamp(z.z(), -1.0, 1.0);
  return std::acos(c) * 180.0 / M_PI;
}

std::vector<Rigid3d> ApplyAlignment(const Sim3d& gt_from_est, const std::vector<Rigid3d>& est) {
  std::vector<Rigid3d> out;
  out.reserve(est.size());
  for (const auto& p : est) out.push_back(gt_from_est.TransformPose(p));
  return out;
}

}  // namespace semslam::eval
