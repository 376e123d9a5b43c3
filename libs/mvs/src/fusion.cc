#include "semslam/mvs/fusion.h"

#include <algorithm>
#include <cmath>
#include <deque>

#include <fmt/format.h>

namespace semslam::mvs {
namespace {

struct FusionQueued {
  size_t view = 0;
  int x = 0, y = 0;
  int steps = 0;
};

struct FusionState {
  const std::vector<FusionView>& views;
  const FusionOptions& o;
  std::vector<Rigid3d> cam_from_world;
  std::vector<std::vector<uint8_t>> fused;  // per view, per pixel
  double min_cos_normal = 0;
};

bool FusionValidDepth(float d) { return d > 0 && std::isfinite(d); }

Eigen::Vector3d FusionWorldNormal(const FusionView& v, int x, int y) {
  if (v.normal.empty()) return Eigen::Vector3d::Zero();
  const float* n = v.normal.row(y) + static_cast<size_t>(x) * 3;
  return v.world_from_cam.rotation * Eigen::Vector3d(n[0], n[1], n[2]);
}

Eigen::Vector3d FusionColor(const FusionView& v, int x, int y) {
  if (v.color.empty()) return Eigen::Vector3d::Constant(128);
  const int c = v.color.channels();
  const uint8_t* p = v.color.row(y) + static_cast<size_t>(x) * c;
  return c >= 3 ? Eigen::Vector3d(p[0], p[1], p[2]) : Eigen::Vector3d::Constant(p[0]);
}

// Whether pixel (x, y) of view j, depth d and world normal n, agrees with the reference point / normal.
bool FusionAgrees(const FusionState& s, size_t j, int x, int y, float d, const Eigen::Vector3d& n,
                  const Eigen::Vector3d& ref_point, const Eigen::Vector3d& ref_normal) {
  const Eigen::Vector3d p = s.cam_from_world[j] * ref_point;
  const auto uv = s.views[j].camera.Project(p);
  if (!uv) return false;
  if (std::abs(p.z() - d) > s.o.max_relative_depth_error * d) return false;
  if ((*uv - Eigen::Vector2d(x, y)).squaredNorm() > s.o.max_reprojection_px * s.o.max_reprojection_px) return false;
  const double nn = n.norm() * ref_normal.norm();
  return !(nn > 0) || n.dot(ref_normal) >= s.min_cos_normal * nn;
}

// Grows the cluster whose reference is pixel (x, y) of view `view`; appends its point when large enough.
void FusionGrowCluster(FusionState* s, size_t view, int x, int y, PointCloud* out) {
  Eigen::Vector3d sum_p = Eigen::Vector3d::Zero(), sum_n = Eigen::Vector3d::Zero(), sum_c = Eigen::Vector3d::Zero();
  Eigen::Vector3d ref_point = Eigen::Vector3d::Zero(), ref_normal = Eigen::Vector3d::Zero();
  int count = 0;
  std::deque<FusionQueued> queue{{view, x, y, 0}};
  while (!queue.empty()) {
    const FusionQueued q = queue.front();
    queue.pop_front();
    const FusionView& v = s->views[q.view];
    const size_t pix = static_cast<size_t>(q.y) * v.depth.width() + q.x;
    if (s->fused[q.view][pix]) continue;
    const float d = v.depth.data()[pix];
    if (!FusionValidDepth(d)) continue;
    const auto pc = v.camera.Backproject(Eigen::Vector2d(q.x, q.y), d);
    if (!pc) continue;
    const Eigen::Vector3d point = v.world_from_cam * *pc;
    const Eigen::Vector3d normal = FusionWorldNormal(v, q.x, q.y);
    if (count == 0) {
      ref_point = point;
      ref_normal = normal;
    } else if (!FusionAgrees(*s, q.view, q.x, q.y, d, normal, ref_point, ref_normal)) {
      continue;
    }
    s->fused[q.view][pix] = 1;
    sum_p += point;
    sum_n += normal;
    sum_c += FusionColor(v, q.x, q.y);
    ++count;
    if (q.steps >= s->o.max_traversal_depth) continue;
    for (size_t j : v.neighbours) {
      const FusionView& w = s->views[j];
      const auto uv = w.camera.Project(s->cam_from_world[j] * point);
      if (!uv) continue;
      const int u = static_cast<int>(std::lround(uv->x())), r = static_cast<int>(std::lround(uv->y()));
      if (u < 0 || r < 0 || u >= w.depth.width() || r >= w.depth.height()) continue;
      if (!s->fused[j][static_cast<size_t>(r) * w.depth.width() + u]) queue.push_back({j, u, r, q.steps + 1});
    }
  }
  if (count < s->o.min_num_pixels) return;
  out->vertices.push_back((sum_p / count).cast<float>());
  const double n = sum_n.norm();
  out->normals.push_back(n > 0 ? Eigen::Vector3f((sum_n / n).cast<float>()) : Eigen::Vector3f::Zero());
  const Eigen::Vector3d c = sum_c / count;
  out->colors.push_back({static_cast<uint8_t>(std::lround(c.x())), static_cast<uint8_t>(std::lround(c.y())),
                         static_cast<uint8_t>(std::lround(c.z()))});
}

}  // namespace

Status FusionOptions::Check() const {
  if (min_num_pixels < 1) return InvalidArgument("--fusion_min_num_pixels must be at least 1");
  if (!(max_reprojection_px > 0)) return InvalidArgument("--fusion_max_reprojection_px must be > 0");
  if (!(max_relative_depth_error > 0)) return InvalidArgument("--fusion_max_depth_error must be > 0");
  if (!(max_normal_angle_deg > 0 && max_normal_angle_deg <= 180))
    return InvalidArgument("--fusion_max_normal_deg must be in (0, 180]");
  if (max_traversal_depth < 0) return InvalidArgument("--fusion_max_traversal_depth must be >= 0");
  if (neighbour_keyframes < 1) return InvalidArgument("--fusion_neighbour_keyframes must be at least 1");
  return Status::Ok();
}

void SetSequenceNeighbours(std::vector<FusionView>* views, int neighbour_keyframes) {
  const auto n = static_cast<std::ptrdiff_t>(views->size());
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    auto& nb = (*views)[static_cast<size_t>(k)].neighbours;
    nb.clear();
    for (std::ptrdiff_t j = std::max<std::ptrdiff_t>(0, k - neighbour_keyframes);
         j <= std::min(n - 1, k + neighbour_keyframes); ++j)
      if (j != k) nb.push_back(static_cast<size_t>(j));
  }
}

Expected<PointCloud> FuseDepthMaps(const std::vector<FusionView>& views, const FusionOptions& options) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  FusionState s{views, options, {}, {}, std::cos(options.max_normal_angle_deg * M_PI / 180.0)};
  for (size_t k = 0; k < views.size(); ++k) {
    const FusionView& v = views[k];
    if (v.depth.channels() != 1)
      return InvalidArgument(fmt::format("fusion: view {} depth has {} channels (expected 1)", k, v.depth.channels()));
    if (v.depth.width() != v.camera.width || v.depth.height() != v.camera.height)
      return InvalidArgument(fmt::format("fusion: view {} depth is {}x{}, its camera {}x{}", k, v.depth.width(),
                                         v.depth.height(), v.camera.width, v.camera.height));
    if (!v.normal.empty() && (v.normal.width() != v.depth.width() || v.normal.height() != v.depth.height() ||
                              v.normal.channels() != 3))
      return InvalidArgument(fmt::format("fusion: view {} normal map does not match its depth (3 channels)", k));
    if (!v.color.empty() && (v.color.width() != v.depth.width() || v.color.height() != v.depth.height()))
      return InvalidArgument(fmt::format("fusion: view {} colour image does not match its depth", k));
    for (size_t j : v.neighbours)
      if (j >= views.size()) return InvalidArgument(fmt::format("fusion: view {} has neighbour {} (of {})", k, j,
                                                                views.size()));
    s.cam_from_world.push_back(v.world_from_cam.Inverse());
    s.fused.emplace_back(v.depth.num_pixels(), 0);
  }
  PointCloud cloud;
  for (size_t k = 0; k < views.size(); ++k)
    for (int y = 0; y < views[k].depth.height(); ++y)
      for (int x = 0; x < views[k].depth.width(); ++x)
        if (!s.fused[k][static_cast<size_t>(y) * views[k].depth.width() + x]) FusionGrowCluster(&s, k, x, y, &cloud);
  return cloud;
}

}  // namespace semslam::mvs
