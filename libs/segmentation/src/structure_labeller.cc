#include "semslam/segmentation/structure_labeller.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include <Eigen/Eigenvalues>

#include "semslam/core/label_set.h"

namespace semslam::segmentation {

Status StructureOptions::Check() const {
  if (grid_step_px < 0) return InvalidArgument("structure grid_step_px must be >= 0 (0 = auto)");
  if (normal_window_cells < 1) return InvalidArgument("structure normal_window_cells must be >= 1");
  if (!(max_curvature > 0 && max_curvature <= 1.0 / 3))
    return InvalidArgument("structure max_curvature must be in (0, 1/3]");
  if (!(max_depth_jump > 0)) return InvalidArgument("structure max_depth_jump must be > 0");
  if (!(horizontal_tolerance_deg > 0 && horizontal_tolerance_deg < 90) ||
      !(vertical_tolerance_deg > 0 && vertical_tolerance_deg < 90))
    return InvalidArgument("structure angle tolerances must be in (0, 90) degrees");
  if (!(plane_distance_m > 0)) return InvalidArgument("structure plane_distance_m must be > 0");
  if (!(min_plane_fraction > 0 && min_plane_fraction < 1))
    return InvalidArgument("structure min_plane_fraction must be in (0, 1)");
  if (!(min_floor_fraction > 0 && min_floor_fraction < 1))
    return InvalidArgument("structure min_floor_fraction must be in (0, 1)");
  if (!(max_beyond_fraction >= 0 && max_beyond_fraction < 1))
    return InvalidArgument("structure max_beyond_fraction must be in [0, 1)");
  if (!(on_plane_fraction >= 0 && on_plane_fraction <= 1))
    return InvalidArgument("structure on_plane_fraction must be in [0, 1]");
  if (!(max_recess_m >= 0)) return InvalidArgument("structure max_recess_m must be >= 0");
  if (!(beyond_margin_m >= 0)) return InvalidArgument("structure beyond_margin_m must be >= 0");
  if (max_walls < 0 || ransac_iterations < 1)
    return InvalidArgument("structure max_walls >= 0, ransac_iterations >= 1");
  if (!(max_depth_m > 0)) return InvalidArgument("structure max_depth_m must be > 0");
  return Status::Ok();
}

namespace {

constexpr double kDegToRad = M_PI / 180.0;

struct GridPoint {
  Eigen::Vector3d p;
  Eigen::Vector3d n;                                 // unit, oriented towards the camera; zero when unknown
  Eigen::Vector3d n_fine = Eigen::Vector3d::Zero();  // same from a smaller window (surface boundaries)
  double tol = 0;                                    // inlier distance at this depth
};

// Least-squares plane through points (PCA); the normal is returned with n . hint >= 0.
void FitPlane(const std::vector<GridPoint>& pts, const std::vector<int>& idx, const Eigen::Vector3d& hint,
              Eigen::Vector3d* n, double* offset) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i : idx) mean += pts[i].p;
  mean /= static_cast<double>(idx.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int i : idx) {
    const Eigen::Vector3d d = pts[i].p - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  *n = es.eigenvectors().col(0).normalized();
  if (n->dot(hint) < 0) *n = -*n;
  *offset = -n->dot(mean);
}

}  // namespace

Expected<StructureResult> LabelStructure(const DepthImage& depth, const Camera& camera_in,
                                         const std::optional<Eigen::Vector3d>& gravity_cam, const StructureOptions& o) {
  SEMSLAM_RETURN_IF_ERROR(o.Check());
  if (depth.empty() || depth.channels() != 1) return InvalidArgument("structure labeller: empty depth image");
  SEMSLAM_RETURN_IF_ERROR(camera_in.Check());
  Camera cam = camera_in;
  if (cam.width != depth.width() || cam.height != depth.height()) {
    const double f = static_cast<double>(depth.width()) / cam.width;
    if (std::abs(cam.height * f - depth.height()) > 1.0)
      return InvalidArgument("structure labeller: depth image " + std::to_string(depth.width()) + "x" +
                             std::to_string(depth.height()) + " does not match the camera " +
                             std::to_string(cam.width) + "x" + std::to_string(cam.height));
    cam = cam.Scaled(f);
  }
  const int W = depth.width(), H = depth.height();
  const bool distorted = cam.HasDistortion();
  std::vector<Eigen::Vector3f> rays;
  if (distorted) {
    rays.resize(static_cast<size_t>(W) * H, Eigen::Vector3f::Zero());
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x)
        if (auto r = cam.Unproject(Eigen::Vector2d(x, y))) rays[static_cast<size_t>(y) * W + x] = r->cast<float>();
  }
  auto point = [&](int x, int y, Eigen::Vector3d* p) -> bool {
    const float d = depth.at(x, y);
    if (!(d > 0) || !std::isfinite(d) || d > o.max_depth_m) return false;
    if (distorted) {
      const Eigen::Vector3f& r = rays[static_cast<size_t>(y) * W + x];
      if (r.z() == 0) return false;
      *p = r.cast<double>() * d;
    } else {
      *p = Eigen::Vector3d((x - cam.cx) / cam.fx * d, (y - cam.cy) / cam.fy * d, d);
    }
    return true;
  };
  auto tolerance = [&](const Eigen::Vector3d& p) { return o.plane_distance_m * std::max(1.0, p.z()); };

  StructureResult result;
  result.labels = LabelImage(W, H, 1, indoor::kUnknown);

  // Grid points; normals by PCA over a window of grid cells (integral images of the point sums,
  // O(1) per point), rejected at depth edges and corners (high curvature).
  const int s =
      o.grid_step_px > 0 ? o.grid_step_px : std::max(1, static_cast<int>(std::lround(std::max(W, H) / 160.0)));
  const int hw = o.normal_window_cells;
  const int gw = (W + s - 1) / s, gh = (H + s - 1) / s;
  std::vector<int> cell(static_cast<size_t>(gw) * gh, -1);
  std::vector<GridPoint> pts;
  pts.reserve(cell.size());
  std::vector<std::array<double, 10>> integral(static_cast<size_t>(gw + 1) * (gh + 1));
  for (auto& a : integral) a.fill(0.0);
  auto I = [&](int gx, int gy) -> std::array<double, 10>& { return integral[static_cast<size_t>(gy) * (gw + 1) + gx]; };
  for (int gy = 0; gy < gh; ++gy)
    for (int gx = 0; gx < gw; ++gx) {
      std::array<double, 10> v{};
      GridPoint g;
      if (point(gx * s, gy * s, &g.p)) {
        g.n.setZero();
        g.tol = tolerance(g.p);
        cell[static_cast<size_t>(gy) * gw + gx] = static_cast<int>(pts.size());
        pts.push_back(g);
        const Eigen::Vector3d& p = g.p;
        v = {1,
             p.x(),
             p.y(),
             p.z(),
             p.x() * p.x(),
             p.x() * p.y(),
             p.x() * p.z(),
             p.y() * p.y(),
             p.y() * p.z(),
             p.z() * p.z()};
      }
      const auto& a = I(gx, gy + 1);
      const auto& b = I(gx + 1, gy);
      const auto& c = I(gx, gy);
      auto& out = I(gx + 1, gy + 1);
      for (int k = 0; k < 10; ++k) out[k] = v[k] + a[k] + b[k] - c[k];
    }
  // Normal of the grid window of radius r cells around (gx, gy); zero at depth edges and corners.
  auto window_normal = [&](int gx, int gy, int r, const Eigen::Vector3d& c) -> Eigen::Vector3d {
    const int x0 = std::max(0, gx - r), x1 = std::min(gw, gx + r + 1);
    const int y0 = std::max(0, gy - r), y1 = std::min(gh, gy + r + 1);
    std::array<double, 10> sum;
    for (int k = 0; k < 10; ++k) sum[k] = I(x1, y1)[k] - I(x0, y1)[k] - I(x1, y0)[k] + I(x0, y0)[k];
    const double n = sum[0];
    if (n < 0.5 * (2 * r + 1) * (2 * r + 1)) return Eigen::Vector3d::Zero();
    const Eigen::Vector3d mean(sum[1] / n, sum[2] / n, sum[3] / n);
    // A window straddling a depth edge: its mean is far from the centre point.
    if (std::abs(mean.z() - c.z()) > o.max_depth_jump * c.z()) return Eigen::Vector3d::Zero();
    Eigen::Matrix3d cov;
    cov << sum[4] / n, sum[5] / n, sum[6] / n, sum[5] / n, sum[7] / n, sum[8] / n, sum[6] / n, sum[8] / n, sum[9] / n;
    cov -= mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    const Eigen::Vector3d ev = es.eigenvalues();
    const double total = ev.sum();
    if (!(total > 0) || ev(0) / total > o.max_curvature) return Eigen::Vector3d::Zero();
    Eigen::Vector3d nrm = es.eigenvectors().col(0).normalized();
    if (nrm.dot(c) > 0) nrm = -nrm;
    return nrm;
  };
  for (int gy = 0; gy < gh; ++gy)
    for (int gx = 0; gx < gw; ++gx) {
      const int ci = cell[static_cast<size_t>(gy) * gw + gx];
      if (ci < 0) continue;
      GridPoint& g = pts[ci];
      g.n = window_normal(gx, gy, hw, g.p);
      g.n_fine = window_normal(gx, gy, std::max(1, hw / 2), g.p);
    }
  const size_t N = pts.size();
  if (N < 50) return result;
  const size_t min_support_plane = std::max<size_t>(20, static_cast<size_t>(o.min_plane_fraction * N));
  const size_t min_support = min_support_plane;

  // Up direction.
  Eigen::Vector3d up(0, -1, 0);
  if (gravity_cam.has_value()) {
    if (!(gravity_cam->norm() > 1e-9) || !gravity_cam->allFinite())
      return InvalidArgument("structure labeller: gravity direction must be a finite non-zero vector");
    up = -gravity_cam->normalized();
  } else {
    result.up_estimated = true;
    for (double deg : {40.0, 25.0, 15.0, 10.0}) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      size_t count = 0;
      const double c = std::cos(deg * kDegToRad);
      for (const GridPoint& g : pts) {
        const double d = g.n.dot(up);
        if (std::abs(d) > c) {
          sum += d > 0 ? g.n : Eigen::Vector3d(-g.n);
          ++count;
        }
      }
      if (count < min_support) break;
      up = sum.normalized();
    }
  }
  result.up_cam = up;

  std::vector<double> height(N);
  for (size_t i = 0; i < N; ++i) height[i] = pts[i].p.dot(up);
  const double cos_h = std::cos(o.horizontal_tolerance_deg * kDegToRad);
  const double sin_v = std::sin(o.vertical_tolerance_deg * kDegToRad);
  std::vector<char> used(N, 0);

  // Floor (sign +1: up-facing, lowest) and ceiling (sign -1: down-facing, highest).
  auto find_horizontal = [&](int sign, uint16_t label) {
    const size_t min_support =
        sign > 0 ? std::max<size_t>(20, static_cast<size_t>(o.min_floor_fraction * N)) : min_support_plane;
    std::vector<int> cand;
    for (size_t i = 0; i < N; ++i)
      if (sign * pts[i].n.dot(up) > cos_h) cand.push_back(static_cast<int>(i));
    if (cand.size() < min_support) return;
    const double bin = o.plane_distance_m;
    double hmin = INFINITY, hmax = -INFINITY;
    for (int i : cand) {
      hmin = std::min(hmin, height[i]);
      hmax = std::max(hmax, height[i]);
    }
    const int nb = static_cast<int>((hmax - hmin) / bin) + 1;
    std::vector<size_t> hist(nb, 0);
    for (int i : cand) ++hist[static_cast<int>((height[i] - hmin) / bin)];
    auto smooth = [&](int b) {
      size_t c = hist[b];
      if (b > 0) c += hist[b - 1];
      if (b + 1 < nb) c += hist[b + 1];
      return c;
    };
    // Visit peaks from the extreme side (lowest for the floor, highest for the ceiling).
    for (int k = 0; k < nb; ++k) {
      const int b = sign > 0 ? k : nb - 1 - k;
      const size_t c = smooth(b);
      if (c < min_support) continue;
      if ((b > 0 && smooth(b - 1) > c) || (b + 1 < nb && smooth(b + 1) > c)) continue;
      double h0 = 0;
      size_t n0 = 0;
      for (int i : cand)
        if (std::abs(height[i] - (hmin + (b + 0.5) * bin)) < 1.5 * bin) {
          h0 += height[i];
          ++n0;
        }
      h0 /= static_cast<double>(std::max<size_t>(n0, 1));
      size_t beyond = 0;
      for (size_t i = 0; i < N; ++i)
        if (sign * (h0 - height[i]) > o.beyond_margin_m + pts[i].tol) ++beyond;
      if (beyond > o.max_beyond_fraction * N) continue;  // something below a floor: a table top
      std::vector<int> inl;
      for (int i : cand)
        if (std::abs(height[i] - h0) < pts[i].tol) inl.push_back(i);
      if (inl.size() < min_support) continue;
      StructurePlane plane;
      plane.label = label;
      // Camera-side orientation: the floor normal points up, the ceiling normal down.
      FitPlane(pts, inl, sign * up, &plane.normal, &plane.offset);
      plane.support = inl.size();
      for (int i : inl) used[i] = 1;
      result.planes.push_back(plane);
      return;
    }
  };
  find_horizontal(+1, indoor::kFloor);
  find_horizontal(-1, indoor::kCeiling);

  // Walls: sequential RANSAC over vertical-normal points; a plane is a wall when almost nothing
  // lies behind it (as seen from the camera).
  std::vector<int> vert;
  for (size_t i = 0; i < N; ++i)
    if (!used[i] && pts[i].n.squaredNorm() > 0 && std::abs(pts[i].n.dot(up)) < sin_v)
      vert.push_back(static_cast<int>(i));
  std::mt19937 rng(o.seed);
  const double cos_v = std::cos(o.vertical_tolerance_deg * kDegToRad);
  int walls = 0;
  std::vector<std::pair<size_t, std::vector<int>>> wall_inliers;  // plane index, inlier grid points
  for (int attempt = 0; attempt < 3 * o.max_walls + 3 && walls < o.max_walls && vert.size() >= min_support; ++attempt) {
    std::uniform_int_distribution<size_t> pick(0, vert.size() - 1);
    // Score hypotheses on a subsample, then recount the best on all candidates.
    std::vector<int> sample;
    const size_t ns = std::min<size_t>(vert.size(), 3000);
    for (size_t k = 0; k < ns; ++k) sample.push_back(vert[ns == vert.size() ? k : pick(rng)]);
    Eigen::Vector3d best_n = Eigen::Vector3d::Zero();
    double best_d = 0;
    size_t best_count = 0;
    for (int it = 0; it < o.ransac_iterations; ++it) {
      const GridPoint& a = pts[vert[pick(rng)]];
      const GridPoint& b = pts[vert[pick(rng)]];
      Eigen::Vector3d n = up.cross(b.p - a.p);
      if (n.norm() < 0.05) continue;
      n.normalize();
      if (std::abs(n.dot(a.n)) < cos_v || std::abs(n.dot(b.n)) < cos_v) continue;
      const double d = -n.dot(a.p);
      size_t count = 0;
      for (int i : sample)
        if (std::abs(n.dot(pts[i].p) + d) < pts[i].tol && std::abs(n.dot(pts[i].n)) > cos_v) ++count;
      if (count > best_count) {
        best_count = count;
        best_n = n;
        best_d = d;
      }
    }
    if (best_count == 0) break;
    auto inliers_of = [&](const Eigen::Vector3d& n, double d) {
      std::vector<int> inl;
      for (int i : vert)
        if (std::abs(n.dot(pts[i].p) + d) < pts[i].tol && std::abs(n.dot(pts[i].n)) > cos_v) inl.push_back(i);
      return inl;
    };
    std::vector<int> inl = inliers_of(best_n, best_d);
    if (inl.size() < min_support) break;
    // Refine, kept vertical. The direction is the mean of the inliers' own normals and the offset
    // the median of their distances: a least-squares fit through the inliers would be tilted by a
    // parallel surface a few cm behind or in front of part of the wall (a window pane or door in
    // its reveal, a picture), which then rotates the far end of the wall out of the inlier band.
    Eigen::Vector3d n = best_n;
    double d = best_d;
    for (int round = 0; round < 2; ++round) {
      Eigen::Vector3d nsum = Eigen::Vector3d::Zero();
      for (int i : inl) nsum += pts[i].n.dot(n) >= 0 ? pts[i].n : Eigen::Vector3d(-pts[i].n);
      nsum -= nsum.dot(up) * up;
      if (!(nsum.norm() > 0.5 * static_cast<double>(inl.size()))) break;
      const Eigen::Vector3d n_new = nsum.normalized();
      std::vector<double> dist;
      dist.reserve(inl.size());
      for (int i : inl) dist.push_back(-n_new.dot(pts[i].p));
      std::nth_element(dist.begin(), dist.begin() + dist.size() / 2, dist.end());
      std::vector<int> inl_new = inliers_of(n_new, dist[dist.size() / 2]);
      if (inl_new.size() < inl.size() / 2) break;
      n = n_new;
      d = dist[dist.size() / 2];
      inl.swap(inl_new);
    }
    if (d < 0) {
      n = -n;
      d = -d;
    }
    std::vector<char> in_plane(N, 0);
    for (int i : inl) in_plane[i] = 1;
    std::vector<int> rest;
    for (int i : vert)
      if (!in_plane[i]) rest.push_back(i);
    vert.swap(rest);
    if (inl.size() < min_support) continue;
    size_t behind = 0;
    for (size_t i = 0; i < N; ++i)
      if (n.dot(pts[i].p) + d < -(o.beyond_margin_m + pts[i].tol)) ++behind;
    if (behind > o.max_beyond_fraction * N) continue;  // a cabinet side, a table edge: not a wall
    StructurePlane plane;
    plane.label = indoor::kWall;
    plane.normal = n;
    plane.offset = d;
    plane.support = inl.size();
    result.planes.push_back(plane);
    wall_inliers.push_back({result.planes.size() - 1, std::move(inl)});
    ++walls;
  }

  // Recesses: a vertical plane parallel to a larger wall and set behind it by a few cm up to
  // max_recess_m is a door or window in its reveal (or a niche), not a wall of the room.
  const double cos_parallel = std::cos(10 * kDegToRad);
  std::vector<char> recess(result.planes.size(), 0);
  for (const auto& [i, inl_i] : wall_inliers)
    for (const auto& [j, inl_j] : wall_inliers) {
      const StructurePlane& a = result.planes[i];
      const StructurePlane& b = result.planes[j];
      if (i == j || 2 * b.support <= a.support || a.normal.dot(b.normal) < cos_parallel) continue;
      std::vector<double> dist;
      dist.reserve(inl_i.size());
      for (int k : inl_i) dist.push_back(b.normal.dot(pts[k].p) + b.offset);  // < 0: behind b
      std::nth_element(dist.begin(), dist.begin() + dist.size() / 2, dist.end());
      const double m = dist[dist.size() / 2];
      if (m < -o.plane_distance_m && m > -o.max_recess_m) recess[i] = 1;
    }
  {
    std::vector<StructurePlane> kept;
    for (size_t i = 0; i < result.planes.size(); ++i)
      if (!recess[i]) kept.push_back(result.planes[i]);
    result.planes.swap(kept);
  }

  // Full-resolution labels: the nearest accepted plane within tolerance whose normal agrees
  // with the pixel's grid normal (when known).
  const double cos_any = std::cos(std::max(o.horizontal_tolerance_deg, o.vertical_tolerance_deg) * kDegToRad);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      Eigen::Vector3d p;
      if (!point(x, y, &p)) continue;
      const int gx = std::min((x + s / 2) / s, gw - 1), gy = std::min((y + s / 2) / s, gh - 1);
      int ci = cell[static_cast<size_t>(gy) * gw + gx];
      const double tol = tolerance(p);
      // The nearest grid point across a depth edge belongs to another surface: its normals say
      // nothing about this pixel.
      if (ci >= 0 && (pts[ci].p - p).norm() > 2 * tol) ci = -1;
      const Eigen::Vector3d n = ci >= 0 ? pts[ci].n : Eigen::Vector3d::Zero();
      const Eigen::Vector3d n_fine = ci >= 0 ? pts[ci].n_fine : Eigen::Vector3d::Zero();
      double best = 1.0;
      uint16_t label = indoor::kUnknown;
      for (const StructurePlane& plane : result.planes) {
        const double dist = std::abs(plane.normal.dot(p) + plane.offset) / tol;
        if (dist >= best) continue;
        // A window straddling the boundary with another surface tilts the wide normal; the
        // narrow one then still sees the pixel's own surface.
        // Close to the plane the pixel lies on it whatever its window normal says: wall and floor
        // pixels along a depth edge (furniture silhouettes) or a corner, whose windows mix surfaces.
        if (dist > o.on_plane_fraction && n.squaredNorm() > 0 && std::abs(n.dot(plane.normal)) < cos_any &&
            !(n_fine.squaredNorm() > 0 && std::abs(n_fine.dot(plane.normal)) >= cos_any))
          continue;
        best = dist;
        label = plane.label;
      }
      result.labels.at(x, y) = label;
    }
  return result;
}

}  // namespace semslam::segmentation
