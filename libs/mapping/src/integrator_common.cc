// The pieces every TSDF integrator shares: depth preparation, the frame context, the voxel update.
#include <algorithm>
#include <cmath>
#include <string>

#include <fmt/format.h>

#include "integrator_internal.h"

namespace semslam::mapping::internal {

namespace {

bool SameCamera(const Camera& a, const Camera& b) {
  return a.model == b.model && a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy &&
         a.cx == b.cx && a.cy == b.cy && a.distortion == b.distortion;
}

}  // namespace

PreparedFrame FramePreparer::Prepare(const FrameInput& in, const IntegratorOptions& options, bool semantic) {
  const DepthImage& depth = *in.depth;
  PreparedFrame f;
  f.width = depth.width();
  f.height = depth.height();
  f.num_pixels = depth.num_pixels();
  f.input = &in;
  f.semantic = semantic;
  UpdateRays(in.camera, f.num_pixels);
  f.rays = rays_.data();
  f.ray_norm = ray_norm_.data();
  f.ray_extent = ray_extent_;
  PrepareDepth(in, options, &f);
  UpdateColorIndex(in, &f);
  return f;
}

// Pixel rays (z = 1) and their norms, recomputed when the camera changes.
void FramePreparer::UpdateRays(const Camera& camera, size_t num_pixels) {
  if (SameCamera(ray_camera_, camera) && rays_.size() == num_pixels) return;
  ray_camera_ = camera;
  rays_.resize(num_pixels);
  ray_norm_.resize(num_pixels);
  float max_x = 0.0f, max_y = 0.0f;
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      const auto r = camera.Unproject(Eigen::Vector2d(x, y));
      const Eigen::Vector3f rf = r ? r->cast<float>() : Eigen::Vector3f(0, 0, 1);
      rays_[static_cast<size_t>(y) * camera.width + x] = rf;
      ray_norm_[static_cast<size_t>(y) * camera.width + x] = rf.norm();
      max_x = std::max(max_x, std::abs(rf.x()));
      max_y = std::max(max_y, std::abs(rf.y()));
    }
  ray_extent_ = std::sqrt(max_x * max_x + max_y * max_y + 1.0f);
}

// Valid depths: 0 outside [min_depth_m, max_depth_m], for NaN and for skipped classes (FilterDepth).
void FramePreparer::PrepareDepth(const FrameInput& in, const IntegratorOptions& options, PreparedFrame* f) {
  depth_.resize(in.depth->num_pixels());
  f->depth = depth_.data();
  const DepthFilterCounts counts =
      FilterDepth(*in.depth, in.labels, options.min_depth_m, options.max_depth_m, options.skip_classes, depth_.data());
  f->valid = counts.valid;
  f->skipped = counts.skipped;
}

// Depth pixel -> colour pixel (nearest, by the size ratio), recomputed when the colour size changes.
void FramePreparer::UpdateColorIndex(const FrameInput& in, PreparedFrame* f) {
  f->color_same_size = in.color != nullptr && in.color->width() == f->width && in.color->height() == f->height;
  if (in.color == nullptr || in.color->empty()) return;
  if (color_w_ != in.color->width() || color_h_ != in.color->height() || color_index_.size() != f->num_pixels) {
    color_w_ = in.color->width();
    color_h_ = in.color->height();
    color_index_.resize(f->num_pixels);
    const double sx = static_cast<double>(in.color->width()) / f->width;
    const double sy = static_cast<double>(in.color->height()) / f->height;
    for (int y = 0; y < f->height; ++y)
      for (int x = 0; x < f->width; ++x) {
        const int cx = std::min(in.color->width() - 1, static_cast<int>((x + 0.5) * sx));
        const int cy = std::min(in.color->height() - 1, static_cast<int>((y + 0.5) * sy));
        color_index_[static_cast<size_t>(y) * f->width + x] = cy * in.color->width() + cx;
      }
  }
  f->color_index = color_index_.data();
}

namespace {

std::string Num(double v) { return fmt::format("{:.6g}", v); }

}  // namespace

Status CheckFrameInGrid(const PreparedFrame& f, const IntegratorOptions& options, const TsdfMap& map,
                        double truncation_m) {
  const Rigid3d& pose = f.input->world_from_cam;
  if (!pose.translation.allFinite() || !pose.rotation.coeffs().allFinite())
    return InvalidArgument(fmt::format("Integrate: the camera pose is not finite (position ({}, {}, {}))",
                                       Num(pose.translation.x()), Num(pose.translation.y()),
                                       Num(pose.translation.z())));
  float max_depth = 0.0f;
  for (size_t i = 0; i < f.num_pixels; ++i) max_depth = std::max(max_depth, f.depth[i]);
  if (max_depth <= 0.0f) return Status::Ok();
  // Every voxel a ray, the band or a frustum slice of this frame visits lies in this box (plus the
  // block rounding and the mesher's +1 neighbours, which kMaxVoxelIndex leaves room for).
  const double voxel = map.voxel_size();
  const double reach = (static_cast<double>(max_depth) + truncation_m) * f.ray_extent + voxel;
  for (int axis = 0; axis < 3; ++axis) {
    const double c = pose.translation[axis];
    const double far = std::abs(c) + reach;
    const double index = far / voxel;
    if (!(index <= kMaxVoxelIndex))
      return InvalidArgument(fmt::format(
          "voxel size {} m (--voxel_size_m): the grid index of point {} = {} m (camera at ({}, {}, {}) m, points up "
          "to {} m away) is {}, beyond the 21-bit key range (|index| <= {} voxels); use a larger voxel or crop the "
          "input",
          Num(voxel), "xyz"[axis], Num(c < 0 ? -far : far), Num(pose.translation.x()), Num(pose.translation.y()),
          Num(pose.translation.z()), Num(max_depth * f.ray_extent), Num(c < 0 ? -index : index), kMaxVoxelIndex));
  }
  if (options.type == IntegratorType::kFast) {
    // The start points' sub-voxel keys wrap every 2^21 cells: a frame must span fewer.
    const double cells = 2.0 * reach / voxel * options.start_voxel_subsampling;
    if (!(cells < static_cast<double>(1 << 21)))
      return InvalidArgument(fmt::format(
          "fast integrator: the frame spans {} start cells of {} m (voxel / start_voxel_subsampling {}), more than "
          "the 21-bit start keys hold ({}); use a larger voxel, a lower start_voxel_subsampling or --max_depth_m",
          Num(cells), Num(voxel / options.start_voxel_subsampling), Num(options.start_voxel_subsampling), 1 << 21));
  }
  return Status::Ok();
}

FrameContext MakeFrameContext(const IntegratorOptions& options, const SemanticOptions& semantic,
                              const PreparedFrame& frame, const TsdfMap& map, double truncation_m) {
  const float voxel = static_cast<float>(map.voxel_size());
  const float trunc = static_cast<float>(truncation_m);
  FrameContext c{&options,
                 &semantic,
                 &frame,
                 voxel,
                 trunc,
                 options.max_weight,
                 TsdfWeighting(options.weighting, options.weight_dropoff, voxel, trunc),
                 {},
                 {},
                 {},
                 {}};
  const Rigid3d& world_from_cam = frame.input->world_from_cam;
  const Rigid3d cam_from_world = world_from_cam.Inverse();
  c.cam_from_world_R = cam_from_world.rotation.toRotationMatrix().cast<float>();
  c.cam_from_world_t = cam_from_world.translation.cast<float>();
  c.world_from_cam_R = world_from_cam.rotation.toRotationMatrix().cast<float>();
  c.world_from_cam_t = world_from_cam.translation.cast<float>();
  return c;
}

VoxelUpdater::VoxelUpdater(const FrameContext& c)
    : input_(c.frame->input),
      semantic_(c.semantic),
      semantic_frame_(c.frame->semantic),
      trunc_(c.truncation),
      max_weight_(c.max_weight),
      color_(c.frame->color_index != nullptr ? c.frame->input->color->data() : nullptr),
      color_index_(c.frame->color_same_size ? nullptr : c.frame->color_index) {}

// Fuses the semantic measurement of pixel `pixel` into one voxel.
void VoxelUpdater::FuseSemantics(int pixel, SemanticVoxel* sv) const {
  const FrameInput& in = *input_;
  if (in.distributions != nullptr) {
    const auto* d = in.distributions->entries.data() + static_cast<size_t>(pixel) * in.distributions->k;
    FuseDistribution(*semantic_, d, in.distributions->k, sv);
  } else if (in.labels != nullptr) {
    const uint16_t label = in.labels->data()[pixel];
    if (!(label == 0 && semantic_->ignore_label_zero)) {
      const float p = in.confidence != nullptr ? in.confidence->data()[pixel] : semantic_->measurement_probability;
      FuseLabel(*semantic_, label, p, sv);
    }
  }
  if (in.instances != nullptr) FuseInstance(in.instances->data()[pixel], sv);
}

}  // namespace semslam::mapping::internal

namespace semslam::mapping {

DepthFilterCounts FilterDepth(const DepthImage& depth, const LabelImage* labels, double min_depth_m,
                              double max_depth_m, const std::vector<uint16_t>& skip_classes, float* out) {
  DepthFilterCounts counts;
  const float min_d = static_cast<float>(min_depth_m), max_d = static_cast<float>(max_depth_m);
  const float* const raw = depth.data();
  if (skip_classes.empty() || labels == nullptr) {
    size_t valid = 0;
    for (size_t i = 0; i < depth.num_pixels(); ++i) {
      const float d = raw[i];
      const bool ok = d >= min_d && d <= max_d;  // false for NaN
      valid += ok ? 1 : 0;
      out[i] = ok ? d : 0.0f;
    }
    counts.valid = valid;
    return counts;
  }
  std::vector<bool> skip(65536, false);
  for (uint16_t s : skip_classes) skip[s] = true;
  for (size_t i = 0; i < depth.num_pixels(); ++i) {
    float d = raw[i];
    if (!(d >= min_d && d <= max_d)) d = 0.0f;  // also NaN
    if (d > 0.0f && skip[labels->data()[i]]) {
      d = 0.0f;
      ++counts.skipped;
    }
    if (d > 0.0f) ++counts.valid;
    out[i] = d;
  }
  return counts;
}

}  // namespace semslam::mapping
