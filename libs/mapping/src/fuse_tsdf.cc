#include "semslam/mapping/fuse_tsdf.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "semslam/core/file_util.h"
#include "semslam/core/label_set.h"
#include "semslam/core/logging.h"
#include "semslam/datasets/frame_source.h"
#include "semslam/io/image_io.h"
#include "semslam/io/ply.h"
#include "semslam/io/trajectory_io.h"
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
  if (dataset.empty()) return InvalidArgument("fuse_tsdf: --dataset is required");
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
  bool has_labels = false, has_confidence = false;
  Rigid3d world_from_cam;
  double read_ms = 0.0;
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

// Reads topk/<frame>.ids.png and .probs.png (W x (K*H), plane r = the (r+1)-th most probable
// class and its probability * 65535) into a distribution image. A pixel whose most probable class
// is 0 carries no label (like an argmax label 0) when ignore_label_zero; otherwise label-0 entries
// are dropped and their mass spreads over the other classes.
Status ReadTopkFor(const fs::path& labels_dir, const RgbdFrame& frame, const TopkReading& r, LoadedFrame* out) {
  const fs::path ids_path = labels_dir / "topk" / (frame.name + ".ids.png");
  const fs::path probs_path = labels_dir / "topk" / (frame.name + ".probs.png");
  SEMSLAM_ASSIGN_OR_RETURN(LabelImage ids, io::ReadLabelPng(ids_path));
  SEMSLAM_ASSIGN_OR_RETURN(LabelImage probs, io::ReadLabelPng(probs_path));
  const int w = frame.depth.width(), h = frame.depth.height();
  if (ids.width() != w || h <= 0 || ids.height() % h != 0 || ids.height() / h < 1)
    return InvalidArgument(fmt::format(
        "{}: top-k id image is {}x{} but the depth image of frame '{}' is {}x{} (expected {} x K*{}: K planes "
        "stacked vertically)",
        ids_path.string(), ids.width(), ids.height(), frame.name, w, h, w, h));
  if (probs.width() != ids.width() || probs.height() != ids.height())
    return InvalidArgument(fmt::format("{}: top-k probability image is {}x{} but its id image {} is {}x{}",
                                       probs_path.string(), probs.width(), probs.height(), ids_path.string(),
                                       ids.width(), ids.height()));
  const int k = ids.height() / h;
  LabelDistributionImage& d = out->distributions;
  d.width = w;
  d.height = h;
  d.k = k;
  d.entries.assign(static_cast<size_t>(w) * h * k, LabelProbability{kNoLabel, 0.0f});
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      LabelProbability* e = d.entries.data() + (static_cast<size_t>(y) * w + x) * k;
      if (r.ignore_label_zero && ids.at(x, y) == 0) continue;  // background / unknown: no measurement
      for (int j = 0; j < k; ++j) {
        const uint16_t id = ids.at(x, j * h + y);
        if (id >= r.num_classes)
          return InvalidArgument(
              fmt::format("{}: class id {} at pixel ({}, {}) of plane {} is not in the label set "
                          "({} classes, labels.csv)",
                          ids_path.string(), id, x, y, j, r.num_classes));
        if (r.ignore_label_zero && id == 0) continue;
        e[j] = {id, std::min(probs.at(x, j * h + y) / 65535.0f, r.max_probability)};
      }
    }
  return Status::Ok();
}

Status ReadLabelsFor(const fs::path& labels_dir, const RgbdFrame& frame, LoadedFrame* out) {
  const fs::path label_path = labels_dir / "labels" / (frame.name + ".png");
  auto labels = io::ReadLabelPng(label_path);
  if (!labels.ok()) return labels.status();
  if (labels->width() != frame.depth.width() || labels->height() != frame.depth.height())
    return InvalidArgument(fmt::format("{}: label image is {}x{} but the depth image of frame '{}' is {}x{}",
                                       label_path.string(), labels->width(), labels->height(), frame.name,
                                       frame.depth.width(), frame.depth.height()));
  out->labels = std::move(*labels);
  out->has_labels = true;
  const fs::path conf_dir = labels_dir / "confidence";
  std::error_code ec;
  if (fs::is_directory(conf_dir, ec)) {
    const fs::path conf_path = conf_dir / (frame.name + ".png");
    auto raw = io::ReadLabelPng(conf_path);  // 16-bit single channel
    if (!raw.ok()) return raw.status();
    if (raw->width() != frame.depth.width() || raw->height() != frame.depth.height())
      return InvalidArgument(fmt::format("{}: confidence image is {}x{} but the depth image of frame '{}' is {}x{}",
                                         conf_path.string(), raw->width(), raw->height(), frame.name,
                                         frame.depth.width(), frame.depth.height()));
    out->confidence = ConfidenceImage(raw->width(), raw->height(), 1, 0.0f);
    for (size_t k = 0; k < raw->num_pixels(); ++k) out->confidence.data()[k] = raw->data()[k] / 65535.0f;
    out->has_confidence = true;
  }
  return Status::Ok();
}

}  // namespace

Expected<FuseTsdfSummary> RunFuseTsdf(const FuseTsdfOptions& options_in) {
  SEMSLAM_RETURN_IF_ERROR(options_in.Check());
  FuseTsdfOptions options = options_in;
  Stopwatch total_watch;
  FuseTsdfSummary summary;
  TimingStats timings;

  datasets::OpenOptions open_options;
  open_options.layout = options.layout;
  SEMSLAM_ASSIGN_OR_RETURN(std::unique_ptr<datasets::FrameSource> source,
                           datasets::OpenDataset(options.dataset, open_options));
  summary.layout = source->layout();
  summary.dataset_frames = source->size();
  summary.depth_registered_to_color = source->depth_registered_to_color();
  if (!source->has_depth())
    return InvalidArgument(
        fmt::format("{}: the dataset ({}) has no depth images to fuse", options.dataset.string(), source->layout()));
  if (source->size() == 0)
    return InvalidArgument(fmt::format("{}: the dataset has no frames", options.dataset.string()));
  if (!summary.depth_registered_to_color) {
    summary.warnings.push_back(fmt::format(
        "{}: depth is not registered to colour ({}): geometry is fused from depth as is; colours and labels are "
        "sampled at the same pixel and may be shifted near depth edges",
        options.dataset.string(), source->layout()));
    SEMSLAM_LOG_WARN("{}", summary.warnings.back());
  }

  // Poses.
  Trajectory traj;
  std::string pose_source;
  if (!options.trajectory.empty()) {
    SEMSLAM_ASSIGN_OR_RETURN(traj, io::ReadTrajectory(options.trajectory));
    pose_source = options.trajectory.string();
  } else {
    if (!source->ground_truth() || source->ground_truth()->empty())
      return InvalidArgument(
          fmt::format("{}: the dataset has no ground-truth poses; pass --trajectory FILE", options.dataset.string()));
    traj = *source->ground_truth();
    pose_source = fmt::format("{} (ground truth)", options.dataset.string());
  }
  if (traj.empty()) return InvalidArgument(fmt::format("{}: trajectory has no poses", pose_source));
  const int64_t tol_ns = static_cast<int64_t>(options.max_pose_time_diff_s * 1e9);

  // Frame selection (with poses, so that keyframes can be chosen before decoding).
  struct Selected {
    size_t index;
    Rigid3d pose;
  };
  std::vector<Selected> selected;
  std::optional<Rigid3d> last_key;
  for (size_t i = options.first_frame; i < source->size(); i += options.stride) {
    if (options.max_frames > 0 && summary.frames_selected >= options.max_frames) break;
    ++summary.frames_selected;
    const int64_t t = source->stamp(i);
    const auto pose = traj.PoseAt(t, PoseLookup::Interpolated(tol_ns, tol_ns));
    if (!pose) {
      if (!options.skip_unposed_frames)
        return InvalidArgument(fmt::format(
            "{}: no pose for frame '{}' (t = {} s): the trajectory covers {} .. {} s ({} poses, tolerance {} s); "
            "pass --skip_unposed_frames to fuse only the covered frames",
            pose_source, source->frame_name(i), FormatNsAsSeconds(t, 6), FormatNsAsSeconds(traj.start_ns(), 6),
            FormatNsAsSeconds(traj.end_ns(), 6), traj.size(), options.max_pose_time_diff_s));
      ++summary.frames_unposed;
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
  if (summary.frames_unposed > 0) {
    summary.warnings.push_back(fmt::format("{}: {} of {} selected frames have no pose and were skipped", pose_source,
                                           summary.frames_unposed, summary.frames_selected));
    SEMSLAM_LOG_WARN("{}", summary.warnings.back());
  }

  // Labels.
  LabelSet label_set = IndoorLabelSet();
  TopkReading topk;
  const bool semantic = !options.labels_dir.empty();
  summary.semantic = semantic;
  if (semantic) {
    std::error_code ec;
    if (!fs::is_directory(options.labels_dir / "labels", ec))
      return NotFound(fmt::format("{}: no labels/ folder (expected the segment output layout labels/<frame>.png)",
                                  options.labels_dir.string()));
    if (fs::exists(options.labels_dir / "labels.csv", ec)) {
      SEMSLAM_ASSIGN_OR_RETURN(label_set, LabelSet::ReadCsv(options.labels_dir / "labels.csv"));
    }
    uint16_t max_id = 0;
    for (const auto& l : label_set.labels()) max_id = std::max(max_id, l.id);
    options.semantic.num_classes = std::max<int>(static_cast<int>(label_set.size()), max_id + 1);
    SEMSLAM_RETURN_IF_ERROR(options.semantic.Check());
    // Top-k: present, wanted, and in the id space of labels.csv (not after segment --indoor).
    const fs::path topk_dir = options.labels_dir / "topk";
    const bool have_topk = fs::is_directory(topk_dir, ec);
    if (options.label_source == LabelSource::kTopk && !have_topk)
      return NotFound(fmt::format("{}: no topk/ folder (--label_source topk needs `segment --topk K` output)",
                                  options.labels_dir.string()));
    if (options.label_source != LabelSource::kArgmax && have_topk) {
      bool indoor = false;
      const fs::path run_json = options.labels_dir / "run.json";
      if (fs::exists(run_json, ec)) {
        SEMSLAM_ASSIGN_OR_RETURN(std::string text, ReadFileToString(run_json));
        // segment's run.json records its resolved options, "indoor" among them.
        const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
        if (j.is_discarded())
          return InvalidArgument(fmt::format("{}: not valid JSON (expected segment's run.json)", run_json.string()));
        if (j.contains("options") && j["options"].is_object() && j["options"].contains("indoor") &&
            j["options"]["indoor"].is_boolean())
          indoor = j["options"]["indoor"].get<bool>();
      }
      if (indoor) {
        const std::string why = fmt::format(
            "{}: topk/ holds the model's class ids but labels/ and labels.csv were merged into the indoor label "
            "set (segment --indoor, {})",
            options.labels_dir.string(), run_json.string());
        if (options.label_source == LabelSource::kTopk)
          return InvalidArgument(why + "; fuse with --label_source argmax, or run segment without --indoor");
        summary.warnings.push_back(why + ": fusing labels/ and confidence/ (argmax)");
        SEMSLAM_LOG_WARN("{}", summary.warnings.back());
      } else {
        topk.enabled = true;
      }
    }
    topk.num_classes = options.semantic.num_classes;
    topk.ignore_label_zero = options.semantic.ignore_label_zero;
    topk.max_probability = options.semantic.max_measurement_probability;
    summary.label_source = topk.enabled ? "topk" : "argmax";
    SEMSLAM_ASSIGN_OR_RETURN(options.integrator.skip_classes, ResolveClasses(options.skip_classes, label_set));
    summary.num_classes = options.semantic.num_classes;
  } else {
    options.integrator.skip_classes.clear();
  }
  options.mesher.label_set = label_set;
  summary.truncation_m = options.integrator.TruncationMetres(options.voxel_size_m);

  SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(options.out_dir));

  // Decoding (prefetch thread) overlapped with integration.
  const double depth_rescale =
      options.depth_units_per_metre > 0 ? source->depth_units_per_metre() / options.depth_units_per_metre : 1.0;
  datasets::ReadOptions read_options;
  read_options.color = options.use_color;
  read_options.depth = true;
  read_options.imu = false;
  std::atomic<bool> cancel{false};
  auto load = [&](const Selected& s) {
    LoadedFrame lf;
    lf.index = s.index;
    lf.world_from_cam = s.pose;
    Stopwatch w;
    auto frame = source->Read(s.index, read_options);
    if (!frame.ok()) {
      lf.status = frame.status();
      return lf;
    }
    lf.frame = std::move(*frame);
    if (depth_rescale != 1.0)
      for (float& d : lf.frame.depth.buffer()) d = static_cast<float>(d * depth_rescale);
    if (semantic) lf.status = ReadLabelsFor(options.labels_dir, lf.frame, &lf);
    if (semantic && lf.status.ok() && topk.enabled) lf.status = ReadTopkFor(options.labels_dir, lf.frame, topk, &lf);
    lf.read_ms = w.ElapsedMs();
    return lf;
  };
  FrameQueue queue(static_cast<size_t>(std::max(1, options.prefetch_frames)));
  std::thread producer;
  if (options.prefetch_frames > 0) {
    producer = std::thread([&] {
      for (const Selected& s : selected) {
        if (cancel.load()) break;
        queue.Push(load(s));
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

  TsdfMap map(options.voxel_size_m);
  TsdfIntegrator integrator(options.integrator, options.semantic);
  Progress progress("fuse_tsdf", selected.size(), options.progress ? options.progress : LogProgress());
  DepthStats first_depth;
  std::string first_name;
  for (size_t k = 0; k < selected.size(); ++k) {
    Stopwatch wait_watch;
    LoadedFrame lf;
    if (options.prefetch_frames > 0) {
      auto item = queue.Pop();
      if (!item) return Internal("fuse_tsdf: the prefetch queue ended early");
      lf = std::move(*item);
    } else {
      lf = load(selected[k]);
    }
    timings.Add("wait", wait_watch.ElapsedMs());
    if (!lf.status.ok()) return lf.status;
    timings.Add("read", lf.read_ms);
    RgbdFrame& frame = lf.frame;
    if (k == 0) {
      first_depth = ComputeDepthStats(frame.depth);
      first_name = frame.name;
    }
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
        summary.topk = lf.distributions.k;
      }
    }
    in.world_from_cam = lf.world_from_cam;
    Stopwatch integrate_watch;
    auto stats = integrator.Integrate(in, &map);
    if (!stats.ok())
      return stats.status().WithContext(fmt::format("{}: frame '{}'", options.dataset.string(), frame.name));
    timings.Add("integrate", integrate_watch.ElapsedMs());
    SEMSLAM_LOG_DEBUG(
        "frame {}: {} valid px, {} blocks touched, {} voxel updates, prepare {:.2f} ms, allocate {:.2f} ms, update "
        "{:.2f} ms",
        frame.name, stats->valid_pixels, stats->blocks_touched, stats->voxel_updates, stats->prepare_ms,
        stats->allocate_ms, stats->update_ms);
    summary.valid_pixels += stats->valid_pixels;
    summary.skipped_pixels += stats->skipped_pixels;
    ++summary.frames_fused;
    if (!progress.Step()) return Status(StatusCode::kCancelled, "fuse_tsdf: cancelled");
  }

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

  Stopwatch mesh_watch;
  Mesher mesher(options.mesher);
  mesher.Update(&map);
  Mesh mesh = mesher.Extract();
  timings.Add("mesh", mesh_watch.ElapsedMs());
  if (mesh.num_faces() == 0)
    return AlgorithmFailed(fmt::format("{}: the map has {} blocks but no surface (no zero crossing with weight >= {})",
                                       options.dataset.string(), map.num_blocks(), options.mesher.min_weight));
  if (!semantic) {
    mesh.labels.clear();
    mesh.confidences.clear();
    mesh.instances.clear();
  }
  summary.blocks = map.num_blocks();
  summary.observed_voxels = map.num_observed_voxels();
  summary.map_bytes = map.MemoryBytes();
  summary.mesh_vertices = mesh.num_vertices();
  summary.mesh_faces = mesh.num_faces();
  mesh.Bounds(&summary.mesh_min, &summary.mesh_max);

  Stopwatch write_watch;
  io::PlyWriteOptions ply;
  ply.encoding = options.ascii_ply ? io::PlyEncoding::kAscii : io::PlyEncoding::kBinaryLittleEndian;
  ply.comment = fmt::format("semslam fuse_tsdf voxel {} m truncation {} m colour {}", options.voxel_size_m,
                            summary.truncation_m, MeshColorModeName(options.mesher.color_mode));
  const fs::path mesh_path = options.out_dir / "mesh.ply";
  SEMSLAM_RETURN_IF_ERROR(io::WritePly(mesh_path, mesh, ply));
  summary.outputs.push_back(mesh_path);
  SEMSLAM_RETURN_IF_ERROR(label_set.WriteCsv(options.out_dir / "labels.csv"));
  summary.outputs.push_back(options.out_dir / "labels.csv");
  if (options.write_point_cloud) {
    PointCloud cloud = mesh;
    cloud.faces.clear();
    cloud.face_labels.clear();
    SEMSLAM_RETURN_IF_ERROR(io::WritePly(options.out_dir / "points.ply", cloud, ply));
    summary.outputs.push_back(options.out_dir / "points.ply");
  }
  if (options.save_map) {
    SEMSLAM_RETURN_IF_ERROR(SaveMap(options.out_dir / "map.tsdf", map));
    summary.outputs.push_back(options.out_dir / "map.tsdf");
  }
  timings.Add("write", write_watch.ElapsedMs());
  for (const std::string& stage : timings.Stages()) summary.timings.emplace_back(stage, timings.Summary(stage));
  summary.total_s = total_watch.ElapsedSeconds();
  summary.peak_rss_bytes = PeakRssBytes();
  return summary;
}

}  // namespace semslam::mapping
