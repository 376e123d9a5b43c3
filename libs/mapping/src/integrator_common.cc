// The pieces every TSDF integrator shares: depth preparation, the frame context, the voxel update.
#include <algorithm>
#include <cmath>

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
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      const auto r = camera.Unproject(Eigen::Vector2d(x, y));
      const Eigen::Vector3f rf = r ? r->cast<float>() : Eigen::Vector3f(0, 0, 1);
      rays_[static_cast<size_t>(y) * camera.width + x] = rf;
      ray_norm_[static_cast<size_t>(y) * camera.width + x] = rf.norm();
    }
}

// Valid depths: 0 outside [min_depth_m, max_depth_m], for NaN and for skipped classes.
void FramePreparer::PrepareDepth(const FrameInput& in, const IntegratorOptions& options, PreparedFrame* f) {
  const DepthImage& depth = *in.depth;
  depth_.resize(depth.num_pixels());
  float* const out_depth = depth_.data();
  f->depth = out_depth;
  const float min_d = static_cast<float>(options.min_depth_m), max_d = static_cast<float>(options.max_depth_m);
  const float* const raw = depth.data();
  if (options.skip_classes.empty() || in.labels == nullptr) {
    size_t valid = 0;
    for (size_t i = 0; i < depth.num_pixels(); ++i) {
      const float d = raw[i];
      const bool ok = d >= min_d && d <= max_d;  // false for NaN
      valid += ok ? 1 : 0;
      out_depth[i] = ok ? d : 0.0f;
    }
    f->valid = valid;
    return;
  }
  std::vector<bool> skip(65536, false);
  for (uint16_t s : options.skip_classes) skip[s] = true;
  for (size_t i = 0; i < depth.num_pixels(); ++i) {
    float d = raw[i];
    if (!(d >= min_d && d <= max_d)) d = 0.0f;  // also NaN
    if (d > 0.0f && skip[in.labels->data()[i]]) {
      d = 0.0f;
      ++f->skipped;
    }
    if (d > 0.0f) ++f->valid;
    out_depth[i] = d;
  }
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
