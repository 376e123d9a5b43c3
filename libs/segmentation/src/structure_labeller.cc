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

// Camera points of depth pixels (the camera already scaled to the depth image).
class DepthPoints {
 public:
  DepthPoints(const DepthImage& depth, const Camera& cam, const StructureOptions& o)
      : depth_(depth), cam_(cam), o_(o), distorted_(cam.HasDistortion()) {
    const int W = depth.width(), H = depth.height();
    if (!distorted_) return;
    rays_.resize(static_cast<size_t>(W) * H, Eigen::Vector3f::Zero());
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x)
        if (auto r = cam.Unproject(Eigen::Vector2d(x, y))) rays_[static_cast<size_t>(y) * W + x] = r->cast<float>();
  }
  int width() const { return depth_.width(); }
  int height() const { return depth_.height(); }
  // False for pixels without valid depth (missing, non-finite, beyond max_depth_m) or ray.
  bool Point(int x, int y, Eigen::Vector3d* p) const {
    const float d = depth_.at(x, y);
    if (!(d > 0) || !std::isfinite(d) || d > o_.max_depth_m) return false;
    if (distorted_) {
      const Eigen::Vector3f& r = rays_[static_cast<size_t>(y) * depth_.width() + x];
      if (r.z() == 0) return false;
      *p = r.cast<double>() * d;
    } else {
      *p = Eigen::Vector3d((x - cam_.cx) / cam_.fx * d, (y - cam_.cy) / cam_.fy * d, d);
    }
    return true;
  }
  // Inlier distance at the depth of p.
  double Tolerance(const Eigen::Vector3d& p) const { return o_.plane_distance_m * std::max(1.0, p.z()); }

 private:
  const DepthImage& depth_;
  const Camera cam_;
  const StructureOptions& o_;
  const bool distorted_;
  std::vector<Eigen::Vector3f> rays_;  // per pixel when distorted; zero for pixels without a ray
};

// Integral image of the point moments (count, sums of x, y, z and of their products) over grid
// cells, for O(1) PCA normals over any window.
class GridMoments {
 public:
  using Moments = std::array<double, 10>;
  GridMoments(int gw, int gh) : gw_(gw), gh_(gh), integral_(static_cast<size_t>(gw + 1) * (gh + 1)) {
    for (auto& a : integral_) a.fill(0.0);
  }
  // Cells are added in row-major order; an invalid cell adds zeros.
  void Add(int gx, int gy, const Moments& v) {
    const auto& a = I(gx, gy + 1);
    const auto& b = I(gx + 1, gy);
    const auto& c = I(gx, gy);
    auto& out = I(gx + 1, gy + 1);
    for (int k = 0; k < 10; ++k) out[k] = v[k] + a[k] + b[k] - c[k];
  }
  static Moments Of(const Eigen::Vector3d& p) {
    return {1,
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
  // Normal of the grid window of radius r cells around (gx, gy) with centre point c; zero at depth
  // edges and corners.
  Eigen::Vector3d WindowNormal(int gx, int gy, int r, const Eigen::Vector3d& c, const StructureOptions& o) const {
    const int x0 = std::max(0, gx - r), x1 = std::min(gw_, gx + r + 1);
    const int y0 = std::max(0, gy - r), y1 = std::min(gh_, gy + r + 1);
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
  }

 private:
  const Moments& I(int gx, int gy) const { return integral_[static_cast<size_t>(gy) * (gw_ + 1) + gx]; }
  Moments& I(int gx, int gy) { return integral_[static_cast<size_t>(gy) * (gw_ + 1) + gx]; }
  int gw_, gh_;
  std::vector<Moments> integral_;
};

// Every step-th pixel's point, with normals by PCA over a window of grid cells (integral images of
// the point sums, O(1) per point), rejected at depth edges and corners (high curvature).
struct PointGrid {
  int step = 1, gw = 0, gh = 0;
  std::vector<int> cell;  // index into pts per grid cell, -1 without a valid point
  std::vector<GridPoint> pts;
};

PointGrid BuildGrid(const DepthPoints& depth, const StructureOptions& o) {
  const int W = depth.width(), H = depth.height();
  PointGrid grid;
  const int s = grid.step =
      o.grid_step_px > 0 ? o.grid_step_px : std::max(1, static_cast<int>(std::lround(std::max(W, H) / 160.0)));
  const int hw = o.normal_window_cells;
  const int gw = grid.gw = (W + s - 1) / s, gh = grid.gh = (H + s - 1) / s;
  grid.cell.assign(static_cast<size_t>(gw) * gh, -1);
  grid.pts.reserve(grid.cell.size());
  GridMoments moments(gw, gh);
  for (int gy = 0; gy < gh; ++gy)
    for (int gx = 0; gx < gw; ++gx) {
      GridMoments::Moments v{};
      GridPoint g;
      if (depth.Point(gx * s, gy * s, &g.p)) {
        g.n.setZero();
        g.tol = depth.Tolerance(g.p);
        grid.cell[static_cast<size_t>(gy) * gw + gx] = static_cast<int>(grid.pts.size());
        grid.pts.push_back(g);
        v = GridMoments::Of(g.p);
      }
      moments.Add(gx, gy, v);
    }
  for (int gy = 0; gy < gh; ++gy)
    for (int gx = 0; gx < gw; ++gx) {
      const int ci = grid.cell[static_cast<size_t>(gy) * gw + gx];
      if (ci < 0) continue;
      GridPoint& g = grid.pts[ci];
      g.n = moments.WindowNormal(gx, gy, hw, g.p, o);
      g.n_fine = moments.WindowNormal(gx, gy, std::max(1, hw / 2), g.p, o);
    }
  return grid;
}

// "Up" from gravity, or estimated from the dominant horizontal normals starting from the camera's
// -y axis with a narrowing cone.
Expected<Eigen::Vector3d> UpDirection(const std::vector<GridPoint>& pts,
                                      const std::optional<Eigen::Vector3d>& gravity_cam, size_t min_support) {
  Eigen::Vector3d up(0, -1, 0);
  if (gravity_cam.has_value()) {
    if (!(gravity_cam->norm() > 1e-9) || !gravity_cam->allFinite())
      return InvalidArgument("structure labeller: gravity direction must be a finite non-zero vector");
    return Eigen::Vector3d(-gravity_cam->normalized());
  }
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
  return up;
}

// What the plane searches share: the grid points, "up", their heights along it and the points
// already taken by a plane.
struct PlaneSearch {
  const std::vector<GridPoint>& pts;
  const Eigen::Vector3d up;
  const StructureOptions& o;
  std::vector<double> height;
  std::vector<char> used;
  PlaneSearch(const std::vector<GridPoint>& p, const Eigen::Vector3d& u, const StructureOptions& opt)
      : pts(p), up(u), o(opt), height(p.size()), used(p.size(), 0) {
    for (size_t i = 0; i < pts.size(); ++i) height[i] = pts[i].p.dot(up);
  }
  size_t size() const { return pts.size(); }
};

// Floor (sign +1: up-facing, lowest) or ceiling (sign -1: down-facing, highest): the first
// height-histogram peak from the extreme side with (almost) nothing beyond it. Marks its inliers
// used and appends it to *planes.
void FindHorizontal(int sign, uint16_t label, size_t min_support, PlaneSearch* search,
                    std::vector<StructurePlane>* planes) {
  const std::vector<GridPoint>& pts = search->pts;
  const std::vector<double>& height = search->height;
  const StructureOptions& o = search->o;
  const size_t N = search->size();
  const double cos_h = std::cos(o.horizontal_tolerance_deg * kDegToRad);
  std::vector<int> cand;
  for (size_t i = 0; i < N; ++i)
    if (sign * pts[i].n.dot(search->up) > cos_h) cand.push_back(static_cast<int>(i));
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
    FitPlane(pts, inl, sign * search->up, &plane.normal, &plane.offset);
    plane.support = inl.size();
    for (int i : inl) search->used[i] = 1;
    planes->push_back(plane);
    return;
  }
}

// Candidates among vert on the vertical plane n . p + d = 0 whose normals agree with it.
std::vector<int> WallInliers(const std::vector<GridPoint>& pts, const std::vector<int>& vert, const Eigen::Vector3d& n,
                             double d, double cos_v) {
  std::vector<int> inl;
  for (int i : vert)
    if (std::abs(n.dot(pts[i].p) + d) < pts[i].tol && std::abs(n.dot(pts[i].n)) > cos_v) inl.push_back(i);
  return inl;
}

// The best of o.ransac_iterations vertical planes through two candidates, scored on a subsample;
// false when no hypothesis has support.
bool WallHypothesis(const PlaneSearch& search, const std::vector<int>& vert, double cos_v, std::mt19937* rng,
                    Eigen::Vector3d* best_n, double* best_d) {
  const std::vector<GridPoint>& pts = search.pts;
  std::uniform_int_distribution<size_t> pick(0, vert.size() - 1);
  // Score hypotheses on a subsample, then recount the best on all candidates.
  std::vector<int> sample;
  const size_t ns = std::min<size_t>(vert.size(), 3000);
  for (size_t k = 0; k < ns; ++k) sample.push_back(vert[ns == vert.size() ? k : pick(*rng)]);
  *best_n = Eigen::Vector3d::Zero();
  *best_d = 0;
  size_t best_count = 0;
  for (int it = 0; it < search.o.ransac_iterations; ++it) {
    const GridPoint& a = pts[vert[pick(*rng)]];
    const GridPoint& b = pts[vert[pick(*rng)]];
    Eigen::Vector3d n = search.up.cross(b.p - a.p);
    if (n.norm() < 0.05) continue;
    n.normalize();
    if (std::abs(n.dot(a.n)) < cos_v || std::abs(n.dot(b.n)) < cos_v) continue;
    const double d = -n.dot(a.p);
    size_t count = 0;
    for (int i : sample)
      if (std::abs(n.dot(pts[i].p) + d) < pts[i].tol && std::abs(n.dot(pts[i].n)) > cos_v) ++count;
    if (count > best_count) {
      best_count = count;
      *best_n = n;
      *best_d = d;
    }
  }
  return best_count > 0;
}

// Refines a wall, kept vertical. The direction is the mean of the inliers' own normals and the
// offset the median of their distances: a least-squares fit through the inliers would be tilted by
// a parallel surface a few cm behind or in front of part of the wall (a window pane or door in its
// reveal, a picture), which then rotates the far end of the wall out of the inlier band.
void RefineWall(const PlaneSearch& search, const std::vector<int>& vert, double cos_v, Eigen::Vector3d* n, double* d,
                std::vector<int>* inl) {
  const std::vector<GridPoint>& pts = search.pts;
  const Eigen::Vector3d& up = search.up;
  for (int round = 0; round < 2; ++round) {
    Eigen::Vector3d nsum = Eigen::Vector3d::Zero();
    for (int i : *inl) nsum += pts[i].n.dot(*n) >= 0 ? pts[i].n : Eigen::Vector3d(-pts[i].n);
    nsum -= nsum.dot(up) * up;
    if (!(nsum.norm() > 0.5 * static_cast<double>(inl->size()))) break;
    const Eigen::Vector3d n_new = nsum.normalized();
    std::vector<double> dist;
    dist.reserve(inl->size());
    for (int i : *inl) dist.push_back(-n_new.dot(pts[i].p));
    std::nth_element(dist.begin(), dist.begin() + dist.size() / 2, dist.end());
    std::vector<int> inl_new = WallInliers(pts, vert, n_new, dist[dist.size() / 2], cos_v);
    if (inl_new.size() < inl->size() / 2) break;
    *n = n_new;
    *d = dist[dist.size() / 2];
    inl->swap(inl_new);
  }
  if (*d < 0) {
    *n = -*n;
    *d = -*d;
  }
}

using WallInlierSets = std::vector<std::pair<size_t, std::vector<int>>>;  // plane index, inlier grid points

// Walls: sequential RANSAC over the unused vertical-normal points; a plane is a wall when almost
// nothing lies behind it (as seen from the camera). Appends the walls to *planes.
WallInlierSets FindWalls(const PlaneSearch& search, size_t min_support, std::vector<StructurePlane>* planes) {
  const std::vector<GridPoint>& pts = search.pts;
  const StructureOptions& o = search.o;
  const size_t N = search.size();
  const double sin_v = std::sin(o.vertical_tolerance_deg * kDegToRad);
  std::vector<int> vert;
  for (size_t i = 0; i < N; ++i)
    if (!search.used[i] && pts[i].n.squaredNorm() > 0 && std::abs(pts[i].n.dot(search.up)) < sin_v)
      vert.push_back(static_cast<int>(i));
  std::mt19937 rng(o.seed);
  const double cos_v = std::cos(o.vertical_tolerance_deg * kDegToRad);
  int walls = 0;
  WallInlierSets wall_inliers;
  for (int attempt = 0; attempt < 3 * o.max_walls + 3 && walls < o.max_walls && vert.size() >= min_support; ++attempt) {
    Eigen::Vector3d n;
    double d;
    if (!WallHypothesis(search, vert, cos_v, &rng, &n, &d)) break;
    std::vector<int> inl = WallInliers(pts, vert, n, d, cos_v);
    if (inl.size() < min_support) break;
    RefineWall(search, vert, cos_v, &n, &d, &inl);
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
    planes->push_back(plane);
    wall_inliers.push_back({planes->size() - 1, std::move(inl)});
    ++walls;
  }
  return wall_inliers;
}

// Recesses: a vertical plane parallel to a larger wall and set behind it by a few cm up to
// max_recess_m is a door or window in its reveal (or a niche), not a wall of the room. Removes
// them from *planes.
void DropRecesses(const std::vector<GridPoint>& pts, const WallInlierSets& wall_inliers, const StructureOptions& o,
                  std::vector<StructurePlane>* planes) {
  const double cos_parallel = std::cos(10 * kDegToRad);
  std::vector<char> recess(planes->size(), 0);
  for (const auto& [i, inl_i] : wall_inliers)
    for (const auto& [j, inl_j] : wall_inliers) {
      const StructurePlane& a = (*planes)[i];
      const StructurePlane& b = (*planes)[j];
      if (i == j || 2 * b.support <= a.support || a.normal.dot(b.normal) < cos_parallel) continue;
      std::vector<double> dist;
      dist.reserve(inl_i.size());
      for (int k : inl_i) dist.push_back(b.normal.dot(pts[k].p) + b.offset);  // < 0: behind b
      std::nth_element(dist.begin(), dist.begin() + dist.size() / 2, dist.end());
      const double m = dist[dist.size() / 2];
      if (m < -o.plane_distance_m && m > -o.max_recess_m) recess[i] = 1;
    }
  std::vector<StructurePlane> kept;
  for (size_t i = 0; i < planes->size(); ++i)
    if (!recess[i]) kept.push_back((*planes)[i]);
  planes->swap(kept);
}

// Full-resolution labels: the nearest accepted plane within tolerance whose normal agrees with the
// pixel's grid normal (when known).
void LabelPixels(const DepthPoints& depth, const PointGrid& grid, const std::vector<StructurePlane>& planes,
                 const StructureOptions& o, LabelImage* labels) {
  const int s = grid.step, gw = grid.gw, gh = grid.gh;
  const std::vector<GridPoint>& pts = grid.pts;
  const double cos_any = std::cos(std::max(o.horizontal_tolerance_deg, o.vertical_tolerance_deg) * kDegToRad);
  for (int y = 0; y < depth.height(); ++y)
    for (int x = 0; x < depth.width(); ++x) {
      Eigen::Vector3d p;
      if (!depth.Point(x, y, &p)) continue;
      const int gx = std::min((x + s / 2) / s, gw - 1), gy = std::min((y + s / 2) / s, gh - 1);
      int ci = grid.cell[static_cast<size_t>(gy) * gw + gx];
      const double tol = depth.Tolerance(p);
      // The nearest grid point across a depth edge belongs to another surface: its normals say
      // nothing about this pixel.
      if (ci >= 0 && (pts[ci].p - p).norm() > 2 * tol) ci = -1;
      const Eigen::Vector3d n = ci >= 0 ? pts[ci].n : Eigen::Vector3d::Zero();
      const Eigen::Vector3d n_fine = ci >= 0 ? pts[ci].n_fine : Eigen::Vector3d::Zero();
      double best = 1.0;
      uint16_t label = indoor::kUnknown;
      for (const StructurePlane& plane : planes) {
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
      labels->at(x, y) = label;
    }
}

// The camera at the depth image's resolution (a scaled camera of the same aspect is accepted).
Expected<Camera> CameraForDepth(const Camera& camera_in, const DepthImage& depth) {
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
  return cam;
}

}  // namespace

Expected<StructureResult> LabelStructure(const DepthImage& depth, const Camera& camera_in,
                                         const std::optional<Eigen::Vector3d>& gravity_cam, const StructureOptions& o) {
  SEMSLAM_RETURN_IF_ERROR(o.Check());
  if (depth.empty() || depth.channels() != 1) return InvalidArgument("structure labeller: empty depth image");
  SEMSLAM_ASSIGN_OR_RETURN(const Camera cam, CameraForDepth(camera_in, depth));
  const DepthPoints points(depth, cam, o);
  StructureResult result;
  result.labels = LabelImage(depth.width(), depth.height(), 1, indoor::kUnknown);

  const PointGrid grid = BuildGrid(points, o);
  const size_t N = grid.pts.size();
  if (N < 50) return result;
  const size_t min_support = std::max<size_t>(20, static_cast<size_t>(o.min_plane_fraction * N));
  SEMSLAM_ASSIGN_OR_RETURN(result.up_cam, UpDirection(grid.pts, gravity_cam, min_support));
  result.up_estimated = !gravity_cam.has_value();

  PlaneSearch search(grid.pts, result.up_cam, o);
  FindHorizontal(+1, indoor::kFloor, std::max<size_t>(20, static_cast<size_t>(o.min_floor_fraction * N)), &search,
                 &result.planes);
  FindHorizontal(-1, indoor::kCeiling, min_support, &search, &result.planes);
  const WallInlierSets wall_inliers = FindWalls(search, min_support, &result.planes);
  DropRecesses(grid.pts, wall_inliers, o, &result.planes);
  LabelPixels(points, grid, result.planes, o, &result.labels);
  return result;
}

}  // namespace semslam::segmentation
