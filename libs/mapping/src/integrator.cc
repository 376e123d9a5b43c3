// The integrator interface: option names and checks, the shared frame checks and preparation, the
// factory and the TsdfIntegrator entry point. The integrators themselves live in
// projective_integrator.cc and ray_casting_integrators.cc.
#include "semslam/mapping/integrator.h"

#include <cmath>

#include <fmt/format.h>
#include <tbb/task_arena.h>

#include "integrator_internal.h"
#include "semslam/core/check.h"
#include "semslam/core/timer.h"
#include "tsdf_integrators.h"

namespace semslam::mapping {

const char* IntegratorTypeName(IntegratorType type) {
  switch (type) {
    case IntegratorType::kSimple:
      return "simple";
    case IntegratorType::kMerged:
      return "merged";
    case IntegratorType::kFast:
      return "fast";
    case IntegratorType::kProjective:
      return "projective";
  }
  return "?";
}

Expected<IntegratorType> ParseIntegratorType(const std::string& name) {
  for (IntegratorType t :
       {IntegratorType::kSimple, IntegratorType::kMerged, IntegratorType::kFast, IntegratorType::kProjective})
    if (name == IntegratorTypeName(t)) return t;
  return InvalidArgument(fmt::format("unknown integrator '{}' (expected simple, merged, fast or projective)", name));
}

Status IntegratorOptions::Check() const {
  if (!(truncation_m >= 0.0) || !std::isfinite(truncation_m))
    return InvalidArgument(fmt::format("truncation_m must be >= 0 (0: use truncation_voxels), got {}", truncation_m));
  if (truncation_m == 0.0 && !(truncation_voxels > 0.0 && std::isfinite(truncation_voxels)))
    return InvalidArgument(fmt::format("truncation_voxels must be > 0, got {}", truncation_voxels));
  if (!(min_depth_m >= 0.0) || !(max_depth_m > min_depth_m) || !std::isfinite(max_depth_m))
    return InvalidArgument(
        fmt::format("depth range must satisfy 0 <= min_depth_m < max_depth_m, got [{}, {}]", min_depth_m, max_depth_m));
  if (!(max_weight > 0.0f)) return InvalidArgument(fmt::format("max_weight must be > 0, got {}", max_weight));
  if (num_threads < 0) return InvalidArgument(fmt::format("num_threads must be >= 0, got {}", num_threads));
  if (!(start_voxel_subsampling >= 1.0 && start_voxel_subsampling <= 1024.0))
    return InvalidArgument(
        fmt::format("start_voxel_subsampling must be in [1, 1024], got {}", start_voxel_subsampling));
  if (max_consecutive_ray_collisions < 0)
    return InvalidArgument(
        fmt::format("max_consecutive_ray_collisions must be >= 0, got {}", max_consecutive_ray_collisions));
  return Status::Ok();
}

// ---- TsdfIntegratorBase ----------------------------------------------------------------------

TsdfIntegratorBase::TsdfIntegratorBase(IntegratorOptions options, SemanticOptions semantic)
    : options_(std::move(options)), semantic_(semantic), preparer_(std::make_unique<internal::FramePreparer>()) {}
TsdfIntegratorBase::~TsdfIntegratorBase() = default;

Status TsdfIntegratorBase::CheckFrame(const FrameInput& in) const {
  SEMSLAM_CHECK_MSG(in.depth != nullptr, "Integrate: FrameInput::depth is null");
  if (in.depth->empty()) return InvalidArgument("Integrate: the frame has no depth image");
  const DepthImage& depth = *in.depth;
  if (depth.channels() != 1) return InvalidArgument("Integrate: depth image must have one channel");
  SEMSLAM_RETURN_IF_ERROR(in.camera.Check());
  if (in.camera.width != depth.width() || in.camera.height != depth.height())
    return InvalidArgument(fmt::format("Integrate: camera is {}x{} but the depth image is {}x{}", in.camera.width,
                                       in.camera.height, depth.width(), depth.height()));
  auto same_size = [&](const auto* img, const char* what) -> Status {
    if (img != nullptr && (img->width() != depth.width() || img->height() != depth.height()))
      return InvalidArgument(fmt::format("Integrate: {} image is {}x{} but the depth image is {}x{}", what,
                                         img->width(), img->height(), depth.width(), depth.height()));
    return Status::Ok();
  };
  SEMSLAM_RETURN_IF_ERROR(same_size(in.labels, "label"));
  SEMSLAM_RETURN_IF_ERROR(same_size(in.confidence, "confidence"));
  SEMSLAM_RETURN_IF_ERROR(same_size(in.instances, "instance"));
  if (in.distributions != nullptr && !in.distributions->empty() &&
      (in.distributions->width != depth.width() || in.distributions->height != depth.height() ||
       in.distributions->k <= 0 ||
       in.distributions->entries.size() != static_cast<size_t>(depth.width()) * depth.height() * in.distributions->k))
    return InvalidArgument("Integrate: label distribution image does not match the depth image");
  if (in.color != nullptr && !in.color->empty() && in.color->channels() != 3)
    return InvalidArgument("Integrate: colour image must have 3 channels");
  if (!options_.skip_classes.empty() && in.labels == nullptr)
    return InvalidArgument("Integrate: skip_classes needs a label image");
  return Status::Ok();
}

// The map's semantic class count (set on first use, then must match) and truncation.
Status TsdfIntegratorBase::PrepareMap(bool semantic, TsdfMap* map) const {
  if (semantic) {
    SEMSLAM_RETURN_IF_ERROR(semantic_.Check());
    if (map->semantic_num_classes() == 0) map->set_semantic_num_classes(semantic_.num_classes);
    if (map->semantic_num_classes() != semantic_.num_classes)
      return InvalidArgument(fmt::format("Integrate: the map's semantic layer has {} classes, the options {}",
                                         map->semantic_num_classes(), semantic_.num_classes));
  }
  if (map->truncation_m() == 0.0) map->set_truncation_m(options_.TruncationMetres(map->voxel_size()));
  return Status::Ok();
}

Expected<IntegrationStats> TsdfIntegratorBase::Integrate(const FrameInput& in, TsdfMap* map) {
  SEMSLAM_RETURN_IF_ERROR(options_.Check());
  SEMSLAM_CHECK_MSG(map != nullptr, "Integrate: map is null");
  SEMSLAM_RETURN_IF_ERROR(CheckFrame(in));
  const bool semantic =
      in.labels != nullptr || (in.distributions != nullptr && !in.distributions->empty()) || in.instances != nullptr;
  SEMSLAM_RETURN_IF_ERROR(PrepareMap(semantic, map));

  Stopwatch prepare_watch;
  const internal::PreparedFrame f = preparer_->Prepare(in, options_, semantic);
  IntegrationStats stats;
  stats.prepare_ms = prepare_watch.ElapsedMs();
  stats.valid_pixels = f.valid;
  stats.skipped_pixels = f.skipped;
  if (f.valid == 0) return stats;
  SEMSLAM_RETURN_IF_ERROR(
      internal::CheckFrameInGrid(f, options_, *map, options_.TruncationMetres(map->voxel_size())));

  const internal::FrameContext c =
      internal::MakeFrameContext(options_, semantic_, f, *map, options_.TruncationMetres(map->voxel_size()));
  const int threads = options_.num_threads > 0 ? options_.num_threads : tbb::task_arena::automatic;
  tbb::task_arena arena(threads);
  arena.execute([&] { IntegrateFrame(c, map, &stats); });
  return stats;
}

std::unique_ptr<TsdfIntegratorBase> MakeTsdfIntegrator(IntegratorOptions options, SemanticOptions semantic) {
  switch (options.type) {
    case IntegratorType::kSimple:
      return std::make_unique<internal::SimpleTsdfIntegrator>(std::move(options), semantic);
    case IntegratorType::kMerged:
      return std::make_unique<internal::MergedTsdfIntegrator>(std::move(options), semantic);
    case IntegratorType::kFast:
      return std::make_unique<internal::FastTsdfIntegrator>(std::move(options), semantic);
    case IntegratorType::kProjective:
      return std::make_unique<internal::ProjectiveTsdfIntegrator>(std::move(options), semantic);
  }
  SEMSLAM_CHECK_MSG(false, "MakeTsdfIntegrator: unknown integrator type");
  return nullptr;
}

// ---- TsdfIntegrator --------------------------------------------------------------------------

TsdfIntegrator::TsdfIntegrator(IntegratorOptions options, SemanticOptions semantic)
    : impl_(MakeTsdfIntegrator(std::move(options), semantic)) {}
TsdfIntegrator::~TsdfIntegrator() = default;

}  // namespace semslam::mapping
