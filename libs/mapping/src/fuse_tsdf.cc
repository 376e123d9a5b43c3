#include "semslam/mapping/fuse_tsdf.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <functional>

#include <fmt/format.h>

#include "semslam/core/file_util.h"
#include "semslam/core/label_set.h"
#include "semslam/core/logging.h"
#include "semslam/datasets/frame_source.h"
#include "semslam/datasets/frame_selection.h"
#include "semslam/io/segmentation_folder.h"
#include "semslam/io/ply.h"
#include "semslam/io/trajectory_io.h"
#include "semslam/io/transform_io.h"
#include "semslam/mapping/decimate.h"
#include "semslam/mapping/map_io.h"
#include "semslam/mapping/tsdf_map.h"

namespace semslam::mapping {
namespace fs = std::filesystem;

const char* LabelSourceName(LabelSource source) {
  switch (source) {
    case LabelSource::kAuto:
      return "auto";
    case LabelSource::kArgmax:
      return "argmax";
    case LabelSource::kTopk:
      return "topk";
  }
  return "?";
}

Expected<LabelSource> ParseLabelSource(const std::string& name) {
  for (LabelSource s : {LabelSource::kAuto, LabelSource::kArgmax, LabelSource::kTopk})
    if (name == LabelSourceName(s)) return s;
  return InvalidArgument(fmt::format("unknown label source '{}' (expected auto, argmax or topk)", name));
}

Status FuseTsdfOptions::Check() const {
  if (!from_map.empty()) {
    if (!dataset.empty() || !trajectory.empty() || !labels_dir.empty())
      return InvalidArgument(fmt::format(
          "--from_map {} re-meshes a saved map: --dataset, --trajectory and --labels are not read (drop them)",
          from_map.string()));
  } else if (dataset.empty()) {
    return InvalidArgument("fuse_tsdf: --dataset is required (or --from_map map.tsdf to re-mesh a saved map)");
  }
  if (out_dir.empty()) return InvalidArgument("fuse_tsdf: --out is required");
  if (!(voxel_size_m > 0.0) || !std::isfinite(voxel_size_m))
    return InvalidArgument(fmt::format("voxel_size_m must be > 0, got {}", voxel_size_m));
  SEMSLAM_RETURN_IF_ERROR(integrator.Check());
  SEMSLAM_RETURN_IF_ERROR(mesher.Check());
  if (stride == 0) return InvalidArgument("stride must be >= 1");
  if (!(depth_units_per_metre >= 0.0))
    return InvalidArgument(
        fmt::format("depth_units_per_metre must be >= 0 (0 = the dataset's), got {}", depth_units_per_metre));
  if (!(max_pose_time_diff_s >= 0.0))
    return InvalidArgument(fmt::format("max_pose_time_diff_s must be >= 0, got {}", max_pose_time_diff_s));
  if (keyframe_min_translation_m < 0.0 || keyframe_min_rotation_deg < 0.0)
    return InvalidArgument("keyframe thresholds must be >= 0");
  if (prefetch_frames < 0) return InvalidArgument("prefetch_frames must be >= 0");
  if (label_provider && !labels_dir.empty())
    return InvalidArgument(fmt::format("--labels {}: labels come from the in-process segmentation (drop --labels)",
                                       labels_dir.string()));
  if (label_provider && !from_map.empty()) return InvalidArgument("--from_map re-meshes a saved map: nothing is segmented");
  if (frames_without_labels != "geometry" && frames_without_labels != "skip" && frames_without_labels != "error")
    return InvalidArgument(fmt::format("--frames_without_labels must be geometry, skip or error, got '{}'",
                                       frames_without_labels));
  const double trunc = integrator.TruncationMetres(voxel_size_m);
  if (trunc < voxel_size_m)
    return InvalidArgument(
        fmt::format("truncation {} m is below one voxel ({} m): the surface would have holes", trunc, voxel_size_m));
  return Status::Ok();
}

namespace {

struct LoadedFrame {
  size_t index = 0;
  Status status;
  RgbdFrame frame;
  LabelImage labels;
  ConfidenceImage confidence;
  LabelDistributionImage distributions;
  LabelImage instances;  // frame-local ids (detection index + 1)
  bool has_labels = false, has_confidence = false, has_instances = false;
  bool missing_labels = false;  // the folder (or the label provider) has no label image for this frame
  Rigid3d world_from_cam;
  double read_ms = 0.0;
  double labels_ms = -1.0;  // label_provider's time (< 0: none called)
};

// Bounded producer/consumer queue of decoded frames.
class FrameQueue {
 public:
  explicit FrameQueue(size_t capacity) : capacity_(std::max<size_t>(1, capacity)) {}
  void Push(LoadedFrame f) {
    std::unique_lock<std::mutex> lock(mutex_);
    not_full_.wait(lock, [&] { return items_.size() < capacity_ || stopped_; });
    if (stopped_) return;
    items_.push_back(std::move(f));
    not_empty_.notify_one();
  }
  std::optional<LoadedFrame> Pop() {
    std::unique_lock<std::mutex> lock(mutex_);
    not_empty_.wait(lock, [&] { return !items_.empty() || done_ || stopped_; });
    if (items_.empty()) return std::nullopt;
    LoadedFrame f = std::move(items_.front());
    items_.pop_front();
    not_full_.notify_one();
    return f;
  }
  void Done() {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
    not_empty_.notify_all();
  }
  void Stop() {
    std::lock_guard<std::mutex> lock(mutex_);
    stopped_ = true;
    not_full_.notify_all();
    not_empty_.notify_all();
  }

 private:
  size_t capacity_;
  std::deque<LoadedFrame> items_;
  bool done_ = false, stopped_ = false;
  std::mutex mutex_;
  std::condition_variable not_full_, not_empty_;
};

// Resolves class names / ids against the label set.
Expected<std::vector<uint16_t>> ResolveClasses(const std::vector<std::string>& names, const LabelSet& set) {
  std::vector<uint16_t> out;
  for (const std::string& n : names) {
    if (n.empty()) continue;
    if (const LabelInfo* info = set.FindByName(n)) {
      out.push_back(info->id);
      continue;
    }
    int64_t id = 0;
    if (ParseInt64(n, &id) && id >= 0 && id < 65535) {
      out.push_back(static_cast<uint16_t>(id));
      continue;
    }
    std::string known;
    for (const auto& l : set.labels()) known += (known.empty() ? "" : ", ") + l.name;
    return InvalidArgument(fmt::format("skip class '{}' is not in the label set (known: {})", n, known));
  }
  return out;
}


// How the top-k images of a segment folder are fused.
struct TopkReading {
  bool enabled = false;
  int num_classes = 0;
  bool ignore_label_zero = true;
  float max_probability = 1.0f;
};

// The frame's top-k images (io::SegmentationFolderReader::ReadTopk: K planes, the (r+1)-th most
// probable class and its probability) as a distribution image. A pixel whose most probable class
// is 0 carries no label (like an argmax label 0) when ignore_label_zero; otherwise label-0 entries
// are dropped and their mass spreads over the other classes.
Status ReadTopkFor(const io::SegmentationFolderReader& folder, const RgbdFrame& frame, const TopkReading& r,
                   LoadedFrame* out) {
  const int w = frame.depth.width(), h = frame.depth.height();
  if (h <= 0)
    return InvalidArgument(fmt::format("{}: frame '{}' has an empty depth image", folder.TopkIdsPath(frame.name).string(),
                                       frame.name));
  SEMSLAM_ASSIGN_OR_RETURN(io::TopkImages topk,
                           folder.ReadTopk(frame.name, w, h, fmt::format("the depth image of frame '{}'", frame.name)));
  const int k = topk.k();
  LabelDistributionImage& d = out->distributions;
  d.width = w;
  d.height = h;
  d.k = k;
  d.entries.assign(static_cast<size_t>(w) * h * k, LabelProbability{kNoLabel, 0.0f});
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      LabelProbability* e = d.entries.data() + (static_cast<size_t>(y) * w + x) * k;
      if (r.ignore_label_zero && topk.ids.at(x, y, 0) == 0) continue;  // background / unknown: no measurement
      for (int j = 0; j < k; ++j) {
        const uint16_t id = topk.ids.at(x, y, j);
        if (id >= r.num_classes)
          return InvalidArgument(
              fmt::format("{}: class id {} at pixel ({}, {}) of plane {} is not in the label set "
                          "({} classes, labels.csv)",
                          folder.TopkIdsPath(frame.name).string(), id, x, y, j, r.num_classes));
        if (r.ignore_label_zero && id == 0) continue;
        e[j] = {id, std::min(topk.probs.at(x, y, j), r.max_probability)};
      }
    }
  return Status::Ok();
}

// Whether instances/ is fused: only a folder whose manifest announces it (segment with a
// detection model), so folders without one (the synth generator's) fuse as before.
bool FusesInstances(const io::SegmentationFolderReader& folder) {
  return folder.has_manifest() && folder.manifest().instances;
}

// labels/<frame>.png and, when the folder has confidence/, confidence/<frame>.png (and instances/
// when fused): all at the depth image's size. A frame without a label image is marked missing
// unless frames_without_labels is "error" (then the read names the file).
Status ReadLabelsFor(const io::SegmentationFolderReader& folder, const std::string& frames_without_labels,
                     const RgbdFrame& frame, LoadedFrame* out) {
  if (frames_without_labels != "error" && !folder.HasLabelsFor(frame.name)) {
    out->missing_labels = true;
    return Status::Ok();
  }
  const std::string what = fmt::format("the depth image of frame '{}'", frame.name);
  const int w = frame.depth.width(), h = frame.depth.height();
  SEMSLAM_ASSIGN_OR_RETURN(out->labels, folder.ReadLabels(frame.name, w, h, what));
  out->has_labels = true;
  if (folder.has_confidence()) {
    SEMSLAM_ASSIGN_OR_RETURN(out->confidence, folder.ReadConfidence(frame.name, w, h, what));
    out->has_confidence = true;
  }
  std::error_code ec;
  if (FusesInstances(folder) && fs::exists(folder.InstancesPath(frame.name), ec)) {
    SEMSLAM_ASSIGN_OR_RETURN(out->instances, folder.ReadInstances(frame.name, w, h, what));
    out->has_instances = true;
  }
  return Status::Ok();
}

// Frame-local instance ids -> map-wide ids (FuseTsdfSummary::instances, fuse_tsdf.h): each local
// instance votes with the instance of the voxel at every 2nd pixel's surface point.
class InstanceAssociator {
 public:
  LabelImage Associate(const LabelImage& local, const FrameInput& in, const TsdfMap& map) {
    std::map<uint16_t, std::map<uint32_t, size_t>> votes;  // local -> map id -> pixels
    std::map<uint16_t, size_t> pixels;
    for (int y = 0; y < local.height(); y += 2)
      for (int x = 0; x < local.width(); x += 2) {
        const uint16_t k = local.at(x, y);
        const float z = in.depth->at(x, y);
        if (k == 0 || !(z > 0) || !std::isfinite(z)) continue;
        ++pixels[k];
        const auto p = in.camera.Backproject(Eigen::Vector2d(x, y), z);
        if (!p) continue;
        const SemanticVoxel* v = map.FindSemanticVoxel(map.VoxelIndexOf(in.world_from_cam * *p));
        if (v != nullptr && v->instance != 0) ++votes[k][v->instance];
      }
    std::map<uint16_t, uint16_t> global;
    for (const auto& [k, n] : pixels) {
      size_t with_id = 0, best_n = 0;
      uint32_t best = 0;
      for (const auto& [id, c] : votes[k]) {
        with_id += c;
        if (c > best_n) {
          best = id;
          best_n = c;
        }
      }
      if (best != 0 && 2 * best_n >= with_id && 5 * best_n >= n) {
        global[k] = static_cast<uint16_t>(best);
      } else if (next_ < 0xFFFF) {
        global[k] = next_++;
      }
    }
    LabelImage out(local.width(), local.height(), 1, 0);
    for (size_t i = 0; i < local.num_pixels(); ++i) {
      const auto it = global.find(local.data()[i]);
      if (it != global.end()) out.data()[i] = it->second;
    }
    return out;
  }
  size_t count() const { return next_ - 1u; }

 private:
  uint16_t next_ = 1;
};

// The dataset, checked for depth and frames; a warning when depth is not registered to colour.
Expected<std::unique_ptr<datasets::FrameSource>> OpenSource(const FuseTsdfOptions& options,
                                                            FuseTsdfSummary* summary) {
  datasets::OpenOptions open_options;
  open_options.layout = options.layout;
  open_options.skip_bad_frames = options.skip_bad_frames;
  SEMSLAM_ASSIGN_OR_RETURN(std::unique_ptr<datasets::FrameSource> source,
                           datasets::OpenDataset(options.dataset, open_options));
  summary->skipped_frames = source->skipped_frames();
  summary->layout = source->layout();
  summary->dataset_frames = source->size();
  summary->depth_registered_to_color = source->depth_registered_to_color();
  if (!source->has_depth())
    return InvalidArgument(
        fmt::format("{}: the dataset ({}) has no depth images to fuse", options.dataset.string(), source->layout()));
  if (source->size() == 0)
    return InvalidArgument(fmt::format("{}: the dataset has no frames", options.dataset.string()));
  if (!summary->depth_registered_to_color) {
    summary->warnings.push_back(fmt::format(
        "{}: depth is not registered to colour ({}): geometry is fused from depth as is; colours and labels are "
        "sampled at the same pixel and may be shifted near depth edges",
        options.dataset.string(), source->layout()));
    SEMSLAM_LOG_WARN("{}", summary->warnings.back());
  }
  return source;
}

// The poses: the trajectory file, else the dataset's ground truth. *pose_source names them.
Expected<Trajectory> LoadPoses(const FuseTsdfOptions& options, const datasets::FrameSource& source,
                               std::string* pose_source) {
  Trajectory traj;
  if (!options.transform.empty() && options.trajectory.empty())
    return InvalidArgument(fmt::format("--transform {} applies to the poses of --trajectory, and none was given",
                                       options.transform.string()));
  if (!options.trajectory.empty()) {
    SEMSLAM_ASSIGN_OR_RETURN(traj, io::ReadTrajectory(options.trajectory));
    *pose_source = options.trajectory.string();
    if (!options.transform.empty()) {
      SEMSLAM_ASSIGN_OR_RETURN(const Eigen::Matrix4d m, io::ReadTransformFile(options.transform));
      const Sim3d target_from_world = io::SimilarityFromMatrix(m);
      for (size_t i = 0; i < traj.size(); ++i) traj.mutable_pose(i) = target_from_world.TransformPose(traj.pose(i));
      *pose_source += " with --transform " + options.transform.string();
    }
  } else {
    if (!source.ground_truth() || source.ground_truth()->empty())
      return InvalidArgument(
          fmt::format("{}: the dataset has no ground-truth poses; pass --trajectory FILE", options.dataset.string()));
    traj = *source.ground_truth();
    *pose_source = fmt::format("{} (ground truth)", options.dataset.string());
  }
  if (traj.empty()) return InvalidArgument(fmt::format("{}: trajectory has no poses", *pose_source));
  return traj;
}

struct Selected {
  size_t index;
  Rigid3d pose;
};

// Frame selection with poses (first_frame, stride, max_frames, then keyframe motion), so that
// keyframes are chosen before decoding.
Expected<std::vector<Selected>> SelectFrames(const FuseTsdfOptions& options, const datasets::FrameSource& source,
                                             const Trajectory& traj, const std::string& pose_source,
                                             FuseTsdfSummary* summary) {
  const int64_t tol_ns = static_cast<int64_t>(options.max_pose_time_diff_s * 1e9);
  std::vector<Selected> selected;
  std::optional<Rigid3d> last_key;
  SEMSLAM_ASSIGN_OR_RETURN(const std::vector<size_t> indices,
                           datasets::SelectFrameIndices({options.first_frame, options.stride, options.max_frames},
                                                        source.size(), options.dataset.string()));
  for (size_t i : indices) {
    ++summary->frames_selected;
    const int64_t t = source.stamp(i);
    const auto pose = traj.PoseAt(t, PoseLookup::Interpolated(tol_ns, tol_ns));
    if (!pose) {
      if (!options.skip_unposed_frames)
        return InvalidArgument(fmt::format(
            "{}: no pose for frame '{}' (t = {} s): the trajectory covers {} .. {} s ({} poses, tolerance {} s); "
            "pass --skip_unposed_frames to fuse only the covered frames",
            pose_source, source.frame_name(i), FormatNsAsSeconds(t, 6), FormatNsAsSeconds(traj.start_ns(), 6),
            FormatNsAsSeconds(traj.end_ns(), 6), traj.size(), options.max_pose_time_diff_s));
      ++summary->frames_unposed;
      continue;
    }
    if (last_key && (options.keyframe_min_translation_m > 0 || options.keyframe_min_rotation_deg > 0)) {
      const bool moved = TranslationDistance(*last_key, *pose) >= options.keyframe_min_translation_m &&
                         options.keyframe_min_translation_m > 0;
      const bool turned = RotationDistanceRad(*last_key, *pose) * 180.0 / M_PI >= options.keyframe_min_rotation_deg &&
                          options.keyframe_min_rotation_deg > 0;
      if (!moved && !turned) continue;
    }
    last_key = *pose;
    selected.push_back({i, *pose});
  }
  if (selected.empty())
    return InvalidArgument(fmt::format("{}: no frame of {} has a pose (trajectory covers {} .. {} s)", pose_source,
                                       options.dataset.string(), FormatNsAsSeconds(traj.start_ns(), 6),
                                       FormatNsAsSeconds(traj.end_ns(), 6)));
  if (summary->frames_unposed > 0) {
    summary->warnings.push_back(fmt::format("{}: {} of {} selected frames have no pose and were skipped", pose_source,
                                            summary->frames_unposed, summary->frames_selected));
    SEMSLAM_LOG_WARN("{}", summary->warnings.back());
  }
  return selected;
}

// What is fused of the segmentation folder: the label set (labels.csv, else the indoor set), the
// classes it has, argmax or top-k (top-k only when its ids are labels.csv's ids: the folder's
// manifest, or what its files show, says whether segment merged into indoor ids).
struct LabelPlan {
  std::optional<io::SegmentationFolderReader> folder;
  FuseTsdfOptions::LabelProvider provider;  // options.label_provider, when set
  LabelSet label_set = IndoorLabelSet();
  TopkReading topk;
};

Expected<bool> UseTopk(const FuseTsdfOptions& options, const io::SegmentationFolderReader& folder,
                       FuseTsdfSummary* summary) {
  const bool have_topk = folder.has_topk();
  if (options.label_source == LabelSource::kTopk && !have_topk)
    return NotFound(fmt::format("{}: no topk/ folder (--label_source topk needs `segment --topk K` output)",
                                options.labels_dir.string()));
  if (options.label_source == LabelSource::kArgmax || !have_topk) return false;
  if (!folder.manifest().indoor_ids) return true;
  const std::string evidence =
      folder.has_manifest() ? folder.manifest_path().string()
                            : "no manifest; inferred: labels.csv is the indoor set and labels/ differ from topk/ plane 0";
  const std::string why = fmt::format(
      "{}: topk/ holds the model's class ids but labels/ and labels.csv were merged into the indoor label "
      "set (segment --indoor, {})",
      options.labels_dir.string(), evidence);
  if (options.label_source == LabelSource::kTopk)
    return InvalidArgument(why + "; fuse with --label_source argmax, or run segment without --indoor");
  summary->warnings.push_back(why + ": fusing labels/ and confidence/ (argmax)");
  SEMSLAM_LOG_WARN("{}", summary->warnings.back());
  return false;
}

// The semantic options of a label set: num_classes (its largest id + 1 at least) and the skip classes.
Status PlanSemanticClasses(FuseTsdfOptions* options, const LabelSet& label_set, FuseTsdfSummary* summary) {
  uint16_t max_id = 0;
  for (const auto& l : label_set.labels()) max_id = std::max(max_id, l.id);
  options->semantic.num_classes = std::max<int>(static_cast<int>(label_set.size()), max_id + 1);
  SEMSLAM_RETURN_IF_ERROR(options->semantic.Check());
  SEMSLAM_ASSIGN_OR_RETURN(options->integrator.skip_classes, ResolveClasses(options->skip_classes, label_set));
  summary->num_classes = options->semantic.num_classes;
  return Status::Ok();
}

// The label_provider's labels of a decoded frame (missing when it gives none), checked against the depth size.
Status ProvideLabelsFor(const FuseTsdfOptions& options, const LabelPlan& plan, LoadedFrame* lf) {
  Stopwatch w;
  const int dw = lf->frame.depth.width(), dh = lf->frame.depth.height();
  SEMSLAM_RETURN_IF_ERROR(plan.provider(lf->index, lf->frame, &lf->labels, &lf->confidence)
                              .WithContext(fmt::format("labelling frame '{}'", lf->frame.name)));
  lf->labels_ms = w.ElapsedMs();
  if (lf->labels.empty()) {
    if (options.frames_without_labels == "error")
      return NotFound(fmt::format("frame '{}': the in-process segmentation gave no labels "
                                  "(--frames_without_labels error)", lf->frame.name));
    lf->missing_labels = true;
    return Status::Ok();
  }
  if (lf->labels.width() != dw || lf->labels.height() != dh)
    return InvalidArgument(fmt::format("frame '{}': label image {}x{} is not the depth image's size {}x{}",
                                       lf->frame.name, lf->labels.width(), lf->labels.height(), dw, dh));
  if (!lf->confidence.empty() && (lf->confidence.width() != dw || lf->confidence.height() != dh))
    return InvalidArgument(fmt::format("frame '{}': confidence image {}x{} is not the depth image's size {}x{}",
                                       lf->frame.name, lf->confidence.width(), lf->confidence.height(), dw, dh));
  lf->has_labels = true;
  lf->has_confidence = !lf->confidence.empty();
  return Status::Ok();
}

// Resolves the label plan and the semantic options (num_classes, skip classes, mesher label set).
Expected<LabelPlan> PlanLabels(FuseTsdfOptions* options, FuseTsdfSummary* summary) {
  LabelPlan plan;
  summary->semantic = !options->labels_dir.empty() || options->label_provider;
  if (options->label_provider) {
    plan.provider = options->label_provider;
    plan.label_set = options->label_provider_set;
    SEMSLAM_RETURN_IF_ERROR(PlanSemanticClasses(options, plan.label_set, summary));
    summary->label_source = "argmax";
  } else if (summary->semantic) {
    std::error_code ec;
    if (!fs::is_directory(options->labels_dir / "labels", ec))
      return NotFound(fmt::format("{}: no labels/ folder (expected the segment output layout labels/<frame>.png)",
                                  options->labels_dir.string()));
    SEMSLAM_ASSIGN_OR_RETURN(plan.folder, io::SegmentationFolderReader::Open(options->labels_dir));
    if (plan.folder->has_label_set()) {
      SEMSLAM_ASSIGN_OR_RETURN(plan.label_set, plan.folder->ReadLabelSet());
    }
    SEMSLAM_RETURN_IF_ERROR(PlanSemanticClasses(options, plan.label_set, summary));
    SEMSLAM_ASSIGN_OR_RETURN(plan.topk.enabled, UseTopk(*options, *plan.folder, summary));
    plan.topk.num_classes = options->semantic.num_classes;
    plan.topk.ignore_label_zero = options->semantic.ignore_label_zero;
    plan.topk.max_probability = options->semantic.max_measurement_probability;
    summary->label_source = plan.topk.enabled ? "topk" : "argmax";
  } else {
    options->integrator.skip_classes.clear();
  }
  options->mesher.label_set = plan.label_set;
  return plan;
}

// Decodes one selected frame: depth (rescaled), colour, labels / confidence / top-k.
LoadedFrame LoadFrame(const FuseTsdfOptions& options, const datasets::FrameSource& source, const LabelPlan& plan,
                      const Selected& s) {
  const double depth_rescale =
      options.depth_units_per_metre > 0 ? source.depth_units_per_metre() / options.depth_units_per_metre : 1.0;
  datasets::ReadOptions read_options;
  read_options.color = options.use_color || static_cast<bool>(plan.provider);  // the provider sees colour
  read_options.depth = true;
  read_options.imu = options.read_imu;
  LoadedFrame lf;
  lf.index = s.index;
  lf.world_from_cam = s.pose;
  Stopwatch w;
  auto frame = source.Read(s.index, read_options);
  if (!frame.ok()) {
    lf.status = frame.status();
    return lf;
  }
  lf.frame = std::move(*frame);
  if (depth_rescale != 1.0)
    for (float& d : lf.frame.depth.buffer()) d = static_cast<float>(d * depth_rescale);
  if (plan.folder) lf.status = ReadLabelsFor(*plan.folder, options.frames_without_labels, lf.frame, &lf);
  if (plan.folder && lf.status.ok() && plan.topk.enabled && !lf.missing_labels)
    lf.status = ReadTopkFor(*plan.folder, lf.frame, plan.topk, &lf);
  lf.read_ms = w.ElapsedMs();
  if (plan.provider) lf.status = ProvideLabelsFor(options, plan, &lf);
  return lf;
}

// The integrator's input for a decoded frame (camera scaled to a depth image of another size).
Expected<FrameInput> MakeFrameInput(const FuseTsdfOptions& options, LoadedFrame& lf, FuseTsdfSummary* summary) {
  RgbdFrame& frame = lf.frame;
  FrameInput in;
  in.depth = &frame.depth;
  in.camera = frame.camera;
  if (in.camera.width != frame.depth.width() || in.camera.height != frame.depth.height()) {
    const double f = static_cast<double>(frame.depth.width()) / in.camera.width;
    if (std::abs(in.camera.height * f - frame.depth.height()) > 0.5)
      return InvalidArgument(fmt::format("{}: frame '{}': depth image {}x{} does not match the camera {}x{}",
                                         options.dataset.string(), frame.name, frame.depth.width(),
                                         frame.depth.height(), in.camera.width, in.camera.height));
    in.camera = in.camera.Scaled(f);
    in.camera.width = frame.depth.width();
    in.camera.height = frame.depth.height();
  }
  if (options.use_color && !frame.color.empty()) in.color = &frame.color;
  if (lf.has_labels) {
    in.labels = &lf.labels;
    if (lf.has_confidence) in.confidence = &lf.confidence;
    if (!lf.distributions.empty()) {
      in.distributions = &lf.distributions;
      summary->topk = lf.distributions.k;
    }
  }
  in.world_from_cam = lf.world_from_cam;
  return in;
}

// What a map gets of each decoded frame: the frame (lf.missing_labels: no label image) and its
// input; the fusion's stats are the sink's.
using LoadedFrameSink = std::function<Status(LoadedFrame& lf, FrameInput& in)>;

// Decodes (in a prefetch thread when options.prefetch_frames > 0) every selected frame and passes
// it to `fuse` ("integrate" timing); frames without labels are skipped when
// frames_without_labels is "skip". `tool` names the progress and the messages.
Status FeedLoadedFrames(const FuseTsdfOptions& options, const char* tool, const datasets::FrameSource& source,
                        const LabelPlan& plan, const std::vector<Selected>& selected, FuseTsdfSummary* summary,
                        TimingStats* timings, DepthStats* first_depth, std::string* first_name,
                        const LoadedFrameSink& fuse) {
  std::atomic<bool> cancel{false};
  FrameQueue queue(static_cast<size_t>(std::max(1, options.prefetch_frames)));
  std::thread producer;
  if (options.prefetch_frames > 0) {
    producer = std::thread([&] {
      for (const Selected& s : selected) {
        if (cancel.load()) break;
        queue.Push(LoadFrame(options, source, plan, s));
      }
      queue.Done();
    });
  }
  struct JoinGuard {
    std::thread* t;
    FrameQueue* q;
    std::atomic<bool>* cancel;
    ~JoinGuard() {
      cancel->store(true);
      q->Stop();
      if (t->joinable()) t->join();
    }
  } join_guard{&producer, &queue, &cancel};

  Progress progress(tool, selected.size(), options.progress ? options.progress : LogProgress());
  for (size_t k = 0; k < selected.size(); ++k) {
    Stopwatch wait_watch;
    LoadedFrame lf;
    if (options.prefetch_frames > 0) {
      auto item = queue.Pop();
      if (!item) return Internal(fmt::format("{}: the prefetch queue ended early", tool));
      lf = std::move(*item);
    } else {
      lf = LoadFrame(options, source, plan, selected[k]);
    }
    timings->Add("wait", wait_watch.ElapsedMs());
    if (!lf.status.ok()) return lf.status;
    timings->Add("read", lf.read_ms);
    if (lf.labels_ms >= 0) timings->Add("labels", lf.labels_ms);
    if (k == 0) {
      *first_depth = ComputeDepthStats(lf.frame.depth);
      *first_name = lf.frame.name;
    }
    summary->frames_without_labels += lf.missing_labels;
    if (lf.missing_labels && options.frames_without_labels == "skip") {
      if (!progress.Step()) return Status(StatusCode::kCancelled, fmt::format("{}: cancelled", tool));
      continue;
    }
    SEMSLAM_ASSIGN_OR_RETURN(FrameInput in, MakeFrameInput(options, lf, summary));
    Stopwatch integrate_watch;
    SEMSLAM_RETURN_IF_ERROR(fuse(lf, in));
    timings->Add("integrate", integrate_watch.ElapsedMs());
    ++summary->frames_fused;
    if (!progress.Step()) return Status(StatusCode::kCancelled, fmt::format("{}: cancelled", tool));
  }
  if (summary->frames_without_labels > 0)
    SEMSLAM_LOG_INFO("{}: {} of {} frames have no label image in {} ({})", tool, summary->frames_without_labels,
                     selected.size(),
                     options.label_provider ? std::string("the in-process segmentation")
                                            : (options.labels_dir / "labels").string(),
                     options.frames_without_labels == "skip" ? "skipped" : "fused as geometry only");
  return Status::Ok();
}

// Integrates every selected frame into *map (FeedLoadedFrames), with instance association.
Status IntegrateFrames(const FuseTsdfOptions& options, const datasets::FrameSource& source, const LabelPlan& plan,
                       const std::vector<Selected>& selected, TsdfMap* map, FuseTsdfSummary* summary,
                       TimingStats* timings, DepthStats* first_depth, std::string* first_name) {
  TsdfIntegrator integrator(options.integrator, options.semantic);
  IntegratorOptions geometry_only = options.integrator;  // frames without a label image: nothing to skip
  geometry_only.skip_classes.clear();
  TsdfIntegrator geometry_integrator(geometry_only, options.semantic);
  InstanceAssociator instances;
  SEMSLAM_RETURN_IF_ERROR(FeedLoadedFrames(
      options, "fuse_tsdf", source, plan, selected, summary, timings, first_depth, first_name,
      [&](LoadedFrame& lf, FrameInput& in) -> Status {
        LabelImage global_instances;
        if (lf.has_instances) {
          global_instances = instances.Associate(lf.instances, in, *map);
          in.instances = &global_instances;
        }
        auto stats = (lf.missing_labels ? geometry_integrator : integrator).Integrate(in, map);
        if (!stats.ok())
          return stats.status().WithContext(fmt::format("{}: frame '{}'", options.dataset.string(), lf.frame.name));
        SEMSLAM_LOG_DEBUG(
            "frame {}: {} valid px, {} blocks touched, {} voxel updates, prepare {:.2f} ms, allocate {:.2f} ms, "
            "update {:.2f} ms",
            lf.frame.name, stats->valid_pixels, stats->blocks_touched, stats->voxel_updates, stats->prepare_ms,
            stats->allocate_ms, stats->update_ms);
        summary->valid_pixels += stats->valid_pixels;
        summary->skipped_pixels += stats->skipped_pixels;
        return Status::Ok();
      }));
  summary->instances = instances.count();
  return Status::Ok();
}

// Meshes the map and writes mesh.ply, labels.csv (and points.ply, map.tsdf when asked).
Status MeshAndWrite(const FuseTsdfOptions& options, const LabelSet& label_set, TsdfMap* map,
                    FuseTsdfSummary* summary, TimingStats* timings) {
  Stopwatch mesh_watch;
  Mesher mesher(options.mesher);
  mesher.Update(map);
  Mesh mesh = mesher.Extract();
  timings->Add("mesh", mesh_watch.ElapsedMs());
  if (mesh.num_faces() == 0)
    return AlgorithmFailed(fmt::format("{}: the map has {} blocks but no surface (no zero crossing with weight >= {})",
                                       options.dataset.string(), map->num_blocks(), options.mesher.min_weight));
  if (!summary->semantic) {
    mesh.labels.clear();
    mesh.confidences.clear();
    mesh.instances.clear();
  }
  summary->mesh_faces_extracted = mesh.num_faces();
  PointCloud cloud;
  if (options.write_point_cloud) cloud = mesh;
  if (options.simplify_to > 0 && mesh.num_faces() > options.simplify_to) {
    Stopwatch simplify_watch;
    DecimateOptions decimate;
    decimate.target_faces = options.simplify_to;
    SEMSLAM_ASSIGN_OR_RETURN(mesh, DecimateMesh(mesh, decimate));
    timings->Add("simplify", simplify_watch.ElapsedMs());
    if (mesh.num_faces() > options.simplify_to)
      summary->warnings.push_back(fmt::format(
          "--simplify_to {}: {} faces remain (vertices on label boundaries and mesh borders are never removed)",
          options.simplify_to, mesh.num_faces()));
  }
  summary->blocks = map->num_blocks();
  summary->observed_voxels = map->num_observed_voxels();
  summary->map_bytes = map->MemoryBytes();
  summary->mesh_vertices = mesh.num_vertices();
  summary->mesh_faces = mesh.num_faces();
  mesh.Bounds(&summary->mesh_min, &summary->mesh_max);

  Stopwatch write_watch;
  io::PlyWriteOptions ply;
  ply.encoding = options.ascii_ply ? io::PlyEncoding::kAscii : io::PlyEncoding::kBinaryLittleEndian;
  ply.comment = fmt::format("semslam fuse_tsdf voxel {} m truncation {} m colour {}", options.voxel_size_m,
                            summary->truncation_m, MeshColorModeName(options.mesher.color_mode));
  const fs::path mesh_path = options.out_dir / "mesh.ply";
  SEMSLAM_RETURN_IF_ERROR(io::WritePly(mesh_path, mesh, ply));
  summary->outputs.push_back(mesh_path);
  SEMSLAM_RETURN_IF_ERROR(label_set.WriteCsv(options.out_dir / "labels.csv"));
  summary->outputs.push_back(options.out_dir / "labels.csv");
  if (options.write_point_cloud) {
    cloud.faces.clear();
    cloud.face_labels.clear();
    SEMSLAM_RETURN_IF_ERROR(io::WritePly(options.out_dir / "points.ply", cloud, ply));
    summary->outputs.push_back(options.out_dir / "points.ply");
  }
  if (options.save_map) {
    SEMSLAM_RETURN_IF_ERROR(SaveMap(options.out_dir / "map.tsdf", *map));
    summary->outputs.push_back(options.out_dir / "map.tsdf");
  }
  timings->Add("write", write_watch.ElapsedMs());
  return Status::Ok();
}

// The from_map path: a saved map (SaveMap) meshed and written as a fused one would be; its label
// set is labels.csv beside the map, which fuse_tsdf writes next to map.tsdf.
Expected<FuseTsdfSummary> RemeshSavedMap(const FuseTsdfOptions& options_in) {
  FuseTsdfOptions options = options_in;
  Stopwatch total_watch;
  FuseTsdfSummary summary;
  TimingStats timings;
  Stopwatch load_watch;
  SEMSLAM_ASSIGN_OR_RETURN(TsdfMap map, LoadMap(options.from_map));
  timings.Add("load_map", load_watch.ElapsedMs());
  if (map.empty()) return InvalidArgument(fmt::format("{}: the saved map has no blocks", options.from_map.string()));
  map.ForEachBlock([](Block& block) { block.updated = true; });  // the mesher meshes updated blocks
  options.voxel_size_m = map.voxel_size();
  options.dataset = options.from_map;  // names the source in MeshAndWrite's messages
  summary.truncation_m = map.truncation_m();
  summary.semantic = map.semantic_num_classes() > 0;
  LabelSet label_set = IndoorLabelSet();
  const fs::path csv = options.from_map.parent_path() / "labels.csv";
  std::error_code ec;
  if (fs::exists(csv, ec)) {
    SEMSLAM_ASSIGN_OR_RETURN(label_set, LabelSet::ReadCsv(csv));
  } else if (summary.semantic) {
    SEMSLAM_LOG_WARN("{}: no labels.csv beside the map; naming its classes with the indoor label set",
                     options.from_map.string());
  }
  summary.num_classes = map.semantic_num_classes();
  options.mesher.label_set = label_set;
  SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(options.out_dir));
  SEMSLAM_RETURN_IF_ERROR(MeshAndWrite(options, label_set, &map, &summary, &timings));
  for (const std::string& stage : timings.Stages()) summary.timings.emplace_back(stage, timings.Summary(stage));
  summary.total_s = total_watch.ElapsedSeconds();
  summary.peak_rss_bytes = PeakRssBytes();
  return summary;
}

}  // namespace

Expected<LabelSet> FeedFusionFrames(FuseTsdfOptions* options, const char* tool, FuseTsdfSummary* summary,
                                    TimingStats* timings, const FusionFrameSink& fuse) {
  SEMSLAM_ASSIGN_OR_RETURN(std::unique_ptr<datasets::FrameSource> source, OpenSource(*options, summary));
  std::string pose_source;
  SEMSLAM_ASSIGN_OR_RETURN(Trajectory traj, LoadPoses(*options, *source, &pose_source));
  SEMSLAM_ASSIGN_OR_RETURN(std::vector<Selected> selected, SelectFrames(*options, *source, traj, pose_source, summary));
  SEMSLAM_ASSIGN_OR_RETURN(LabelPlan plan, PlanLabels(options, summary));
  DepthStats first_depth;
  std::string first_name;
  SEMSLAM_RETURN_IF_ERROR(FeedLoadedFrames(*options, tool, *source, plan, selected, summary, timings, &first_depth,
                                           &first_name, [&](LoadedFrame& lf, FrameInput& in) -> Status {
                                             if (lf.missing_labels) in.labels = nullptr;
                                             return fuse(in, lf.frame.name).WithContext(fmt::format(
                                                 "{}: frame '{}'", options->dataset.string(), lf.frame.name));
                                           }));
  return plan.label_set;
}

Expected<FuseTsdfSummary> RunFuseTsdf(const FuseTsdfOptions& options_in) {
  SEMSLAM_RETURN_IF_ERROR(options_in.Check());
  if (!options_in.from_map.empty()) return RemeshSavedMap(options_in);
  FuseTsdfOptions options = options_in;
  Stopwatch total_watch;
  FuseTsdfSummary summary;
  TimingStats timings;

  SEMSLAM_ASSIGN_OR_RETURN(std::unique_ptr<datasets::FrameSource> source, OpenSource(options, &summary));
  std::string pose_source;
  SEMSLAM_ASSIGN_OR_RETURN(Trajectory traj, LoadPoses(options, *source, &pose_source));
  SEMSLAM_ASSIGN_OR_RETURN(std::vector<Selected> selected, SelectFrames(options, *source, traj, pose_source, &summary));
  SEMSLAM_ASSIGN_OR_RETURN(LabelPlan plan, PlanLabels(&options, &summary));
  summary.truncation_m = options.integrator.TruncationMetres(options.voxel_size_m);
  SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(options.out_dir));

  TsdfMap map(options.voxel_size_m);
  DepthStats first_depth;
  std::string first_name;
  SEMSLAM_RETURN_IF_ERROR(
      IntegrateFrames(options, *source, plan, selected, &map, &summary, &timings, &first_depth, &first_name));
  if (map.empty()) {
    const double units =
        options.depth_units_per_metre > 0 ? options.depth_units_per_metre : source->depth_units_per_metre();
    return FailedPrecondition(fmt::format(
        "{}: the fused map is empty: no depth in [{}, {}] m in {} frames (frame '{}': {} of {} depth pixels valid, "
        "median {:.3f} m with {} depth units per metre): check the depth scale (--depth_units_per_metre) and "
        "--min_depth_m/--max_depth_m",
        options.dataset.string(), options.integrator.min_depth_m, options.integrator.max_depth_m, summary.frames_fused,
        first_name, first_depth.valid, first_depth.total, first_depth.median_m, units));
  }
  SEMSLAM_RETURN_IF_ERROR(MeshAndWrite(options, plan.label_set, &map, &summary, &timings));
  for (const std::string& stage : timings.Stages()) summary.timings.emplace_back(stage, timings.Summary(stage));
  summary.total_s = total_watch.ElapsedSeconds();
  summary.peak_rss_bytes = PeakRssBytes();
  return summary;
}

}  // namespace semslam::mapping
