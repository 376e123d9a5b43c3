#include "semslam/vio/vio_run.h"

#include <algorithm>
#include <functional>
#include <cmath>
#include <map>
#include <memory>
#include <sstream>

#include "semslam/core/file_util.h"
#include "semslam/core/label_set.h"
#include "semslam/core/trajectory.h"
#include "semslam/datasets/frame_source.h"
#include "semslam/datasets/frame_selection.h"
#include "semslam/io/segmentation_folder.h"
#include "semslam/io/trajectory_io.h"
#include "semslam/vio/depth_registration.h"

namespace semslam::vio {

Rigid3d DefaultKinectColorFromDepth() {
  Eigen::Matrix4d m;
  m << 9.9996518012567637e-01, 2.6765126468950343e-03, -7.9041012313000904e-03, -2.5558943178152542e-02,
      -2.7409311281316700e-03, 9.9996302803027592e-01, -8.1504520778013286e-03, 1.0109636268061706e-04,
      7.8819942130445332e-03, 8.1718328771890631e-03, 9.9993554558014031e-01, 2.0318321729487039e-03, 0, 0, 0, 1;
  return Rigid3d::FromMatrix(m);
}

Status VioRunOptions::Check() const {
  if (dataset.empty()) return InvalidArgument("--dataset is required");
  if (out_dir.empty()) return InvalidArgument("--out is required");
  if (stride == 0) return InvalidArgument("--stride must be >= 1");
  if (unregistered_depth != "register" && unregistered_depth != "as_is")
    return InvalidArgument("unregistered_depth must be 'register' or 'as_is', got '" + unregistered_depth + "'");
  if (!(depth_fx > 0 && depth_fy > 0)) return InvalidArgument("depth_fx / depth_fy must be > 0");
  if (unregistered_color_fx < 0 || unregistered_color_fy < 0)
    return InvalidArgument("unregistered_color_fx / fy must be >= 0 (0 = the dataset's intrinsics)");
  if (depth_noise_source != "auto" && depth_noise_source != "config")
    return InvalidArgument("depth_noise_source must be auto or config, got '" + depth_noise_source + "'");
  if (!(noise_free_sigma0_m > 0) || !(noise_free_k_per_m >= 0))
    return InvalidArgument("noise_free_sigma0_m must be > 0 and noise_free_k_per_m >= 0");
  if (imu != "auto" && imu != "on" && imu != "off")
    return InvalidArgument("--imu must be auto, on or off, got '" + imu + "'");
  if (pose_frame != "auto" && pose_frame != "color" && pose_frame != "depth")
    return InvalidArgument("pose_frame must be auto, color or depth, got '" + pose_frame + "'");
  if (loop_closure != "on" && loop_closure != "off")
    return InvalidArgument("--loop_closure must be on or off, got '" + loop_closure + "'");
  SEMSLAM_RETURN_IF_ERROR(loop.Check());
  SEMSLAM_RETURN_IF_ERROR(pose_graph.Check());
  return odometry.Check();
}

namespace {

// How depth is used: the colour camera (re-projection target), the depth camera of unregistered
// depth, and which sensor's poses trajectory.txt holds.
struct DepthSetup {
  Camera camera;
  Camera depth_camera;
  bool register_depth = false;
  bool depth_frame = false;  // poses of the depth sensor (world_from_color * color_from_depth)
};

// Resolves depth registration, the depth noise model ("auto" on noise-free datasets) and the
// pose frame; fills the summary's depth fields.
DepthSetup ResolveDepth(const datasets::FrameSource& source, VioRunOptions* options, VioSummary* summary) {
  DepthSetup d;
  summary->layout = source.layout();
  summary->depth_registered = source.depth_registered_to_color();
  d.register_depth = !summary->depth_registered && options->unregistered_depth == "register";
  summary->depth_handling = summary->depth_registered ? "registered" : options->unregistered_depth;
  summary->depth_noise_model = "config";
  if (options->depth_noise_source == "auto" && source.has_depth() && source.depth_units_per_metre() > 0 &&
      source.depth_noise_free()) {
    DepthNoiseModel& dn = options->odometry.window.depth_noise;
    dn.sigma0_m = std::max(options->noise_free_sigma0_m, 1.0 / source.depth_units_per_metre());
    dn.k_per_m = options->noise_free_k_per_m;
    options->odometry.pose.depth_noise = dn;
    summary->depth_noise_model = "noise_free";
  }
  d.camera = source.camera();
  if (d.register_depth && options->unregistered_color_fx > 0) {
    d.camera = Camera::Pinhole(d.camera.width, d.camera.height, options->unregistered_color_fx,
                               options->unregistered_color_fy, options->unregistered_color_cx,
                               options->unregistered_color_cy);
  }
  d.depth_frame = options->pose_frame == "depth" || (options->pose_frame == "auto" && d.register_depth);
  summary->pose_frame = d.depth_frame ? "depth" : "color";
  d.depth_camera = Camera::Pinhole(d.camera.width, d.camera.height, options->depth_fx, options->depth_fy,
                                   options->depth_cx, options->depth_cy);
  return d;
}

// The odometry's inputs for one frame: grey image, depth (registered to colour when asked) and
// the dynamic-object mask (empty without labels).
struct FrameInputs {
  int64_t t_ns = 0;
  GrayImage gray;
  DepthImage depth;
  GrayImage mask;
};

// The dynamic-object filter: a segment folder and the class ids whose pixels are ignored.
struct DynamicMasks {
  std::optional<io::SegmentationFolderReader> folder;
  std::vector<int> classes;
};

Expected<FrameInputs> ReadFrameInputs(const datasets::FrameSource& source, size_t i, const datasets::ReadOptions& read,
                                      DepthSetup* depth_setup, const VioRunOptions& options,
                                      const DynamicMasks& dynamic, VioSummary* summary) {
  // A frame whose colour or depth cannot be read (missing, corrupt, of the wrong type or size) is
  // an error naming the file, never a frame tracked without depth.
  auto frame = source.Read(i, read);
  if (!frame.ok()) return frame.status();
  RgbdFrame& f = *frame;
  FrameInputs in;
  in.t_ns = f.t_ns;
  in.gray = !f.gray.empty() ? f.gray : ToGray(f.color);
  in.depth = f.depth;
  if (depth_setup->register_depth && !in.depth.empty()) {
    depth_setup->depth_camera.width = in.depth.width();
    depth_setup->depth_camera.height = in.depth.height();
    in.depth = RegisterDepthToColor(in.depth, depth_setup->depth_camera, depth_setup->camera, options.color_from_depth);
  }
  if (!in.depth.empty() && (in.depth.width() != in.gray.width() || in.depth.height() != in.gray.height()))
    return InvalidArgument(source.root().string() + ": frame '" + f.name + "': depth is " +
                           std::to_string(in.depth.width()) + "x" + std::to_string(in.depth.height()) +
                           ", the colour image " + std::to_string(in.gray.width()) + "x" +
                           std::to_string(in.gray.height()) + " (unregistered_depth as_is needs both of one size)");
  if (dynamic.folder && dynamic.folder->HasLabelsFor(f.name)) {
    SEMSLAM_ASSIGN_OR_RETURN(LabelImage labels, dynamic.folder->ReadLabels(f.name));
    if (labels.width() == in.gray.width() && labels.height() == in.gray.height()) {
      in.mask = GrayImage(in.gray.width(), in.gray.height(), 1, 255);
      for (size_t p = 0; p < labels.num_pixels(); ++p)
        if (std::find(dynamic.classes.begin(), dynamic.classes.end(), labels.data()[p]) != dynamic.classes.end())
          in.mask.data()[p] = 0;
      ++summary->frames_with_mask;
    }
  }
  return in;
}

// Counts, tracking gaps and timing statistics of the run; fails when tracking never started.
Status Summarize(const std::vector<FrameResult>& results, const TimingStats& timings, const VioRunOptions& options,
                 VioSummary* summary) {
  bool ever = false;
  std::optional<size_t> gap_start;
  size_t previous_index = 0;  // the last frame before r (indices step by --stride)
  double feat = 0, inl = 0;
  for (const FrameResult& r : results) {
    feat += r.num_features;
    inl += r.num_inliers;
    if (r.is_keyframe) ++summary->keyframes;
    const bool ok = r.state == TrackingState::kTracking || r.state == TrackingState::kReinitialized ||
                    r.state == TrackingState::kInertial || r.state == TrackingState::kRecovered;
    if (r.state == TrackingState::kInertial) ++summary->inertial_frames;
    if (r.state == TrackingState::kRecovered) ++summary->recovered_frames;
    if (r.state == TrackingState::kReinitialized) ++summary->reinitializations;
    if (ok) {
      ++summary->tracked_frames;
      if (gap_start) summary->gaps.emplace_back(*gap_start, previous_index);
      gap_start.reset();
      ever = true;
    } else {
      ++summary->lost_frames;
      if (!gap_start) gap_start = r.index;
    }
    previous_index = r.index;
  }
  if (gap_start) summary->gaps.emplace_back(*gap_start, results.back().index);
  summary->frames = results.size();
  summary->mean_features = feat / results.size();
  summary->mean_inliers = inl / results.size();
  summary->frontend = timings.Summary("frontend");
  summary->tracking = timings.Summary("tracking");
  summary->backend = timings.Summary("backend");
  summary->total = timings.Summary("total");
  if (!ever)
    return AlgorithmFailed(options.dataset.string() + ": tracking never initialized (no frame had " +
                           std::to_string(options.odometry.min_init_features) + " features with valid depth)");
  return Status::Ok();
}

// trajectory.txt, keyframes.txt, timings.csv, features.csv, tracking.txt (each atomic).
Status WriteOutputs(const std::vector<FrameResult>& results, std::vector<Rigid3d> poses, bool depth_frame,
                    const VioRunOptions& options, const VioSummary& summary) {
  if (depth_frame)
    for (Rigid3d& p : poses) p = p * options.color_from_depth;
  Trajectory trajectory, keyframes, causal;
  for (size_t i = 0; i < results.size(); ++i) {
    SEMSLAM_RETURN_IF_ERROR(trajectory.Append(results[i].t_ns, poses[i]));
    const Rigid3d at_tracking =
        depth_frame ? results[i].world_from_cam * options.color_from_depth : results[i].world_from_cam;
    SEMSLAM_RETURN_IF_ERROR(causal.Append(results[i].t_ns, at_tracking));
    if (results[i].is_keyframe) SEMSLAM_RETURN_IF_ERROR(keyframes.Append(results[i].t_ns, poses[i]));
  }
  io::TrajectoryWriteOptions wo;
  SEMSLAM_RETURN_IF_ERROR(io::WriteTrajectory(options.out_dir / "trajectory.txt", trajectory, wo));
  SEMSLAM_RETURN_IF_ERROR(io::WriteTrajectory(options.out_dir / "keyframes.txt", keyframes, wo));
  SEMSLAM_RETURN_IF_ERROR(io::WriteTrajectory(options.out_dir / "odometry.txt", causal, wo));
  SEMSLAM_RETURN_IF_ERROR(AtomicWrite(options.out_dir / "timings.csv", [&](std::ostream& os) {
    os << "index,t,frontend_ms,tracking_ms,backend_ms,total_ms\n";
    for (const FrameResult& r : results)
      os << r.index << ',' << FormatNsAsSeconds(r.t_ns, 6) << ',' << r.frontend_ms << ',' << r.tracking_ms << ','
         << r.backend_ms << ',' << (r.frontend_ms + r.tracking_ms + r.backend_ms) << '\n';
    return Status::Ok();
  }));
  SEMSLAM_RETURN_IF_ERROR(AtomicWrite(options.out_dir / "features.csv", [&](std::ostream& os) {
    os << "index,t,features,tracked,detected,with_depth,landmarks_tracked,inliers,keyframe\n";
    for (const FrameResult& r : results)
      os << r.index << ',' << FormatNsAsSeconds(r.t_ns, 6) << ',' << r.num_features << ',' << r.num_tracked << ','
         << r.num_detected << ',' << r.num_with_depth << ',' << r.num_landmarks_tracked << ',' << r.num_inliers << ','
         << (r.is_keyframe ? 1 : 0) << '\n';
    return Status::Ok();
  }));
  return AtomicWrite(options.out_dir / "tracking.txt", [&](std::ostream& os) {
    os << "# index t state keyframe inliers\n";
    for (const FrameResult& r : results)
      os << r.index << ' ' << FormatNsAsSeconds(r.t_ns, 6) << ' ' << TrackingStateName(r.state) << ' '
         << (r.is_keyframe ? 1 : 0) << ' ' << r.num_inliers << '\n';
    os << "# gaps (first last):";
    for (const auto& [a, b] : summary.gaps) os << ' ' << a << '-' << b;
    os << '\n';
    return Status::Ok();
  });
}

// The IMU stream (in camera time), noise and extrinsic from the dataset when options.imu asks.
Status SetupImu(const datasets::FrameSource& source, const VioRunOptions& options, RgbdOdometry* odometry,
                VioSummary* summary) {
  const bool available = source.has_imu() && source.imu_has_gyro();
  if (options.imu == "on" && !available)
    return FailedPrecondition(options.dataset.string() + ": --imu on, but the dataset has no IMU samples with gyroscope");
  if (options.imu == "off" || !available) return Status::Ok();
  ImuSamples samples = source.imu();
  const auto offset_ns = static_cast<int64_t>(std::llround(source.imu_time_offset_s() * 1e9));
  for (ImuSample& s : samples) s.t_ns -= offset_ns;  // t_cam = t_imu - offset
  odometry->SetImu(std::move(samples), source.imu_from_cam().value_or(Rigid3d::Identity()));
  summary->imu_used = true;
  return Status::Ok();
}

// Loop closure over the run: the detector fed with tracked keyframes, then the pose graph.
struct VioLoopClosure {
  Vocabulary vocabulary;
  std::unique_ptr<LoopDetector> detector;
  std::vector<size_t> result_index;  // detector keyframe id -> index into the results
  std::vector<LoopConstraint> loops;
  // Relocalization: the keyframes that began a tracking segment after a loss; while the current
  // segment is not tied to the map, its first kRelocalizationKeyframes keyframes query for it.
  std::vector<size_t> segment_starts;
  bool relocalizing = false;
  int relocalization_tries = 0;
};

// Keyframes of a new tracking segment that try to relocalize (then loop detection resumes).
constexpr int kRelocalizationKeyframes = 20;

Expected<std::unique_ptr<VioLoopClosure>> SetupLoopClosure(const VioRunOptions& options, const Camera& camera,
                                                            VioSummary* summary) {
  if (options.loop_closure != "on") return std::unique_ptr<VioLoopClosure>();
  const std::filesystem::path file = options.vocabulary.empty() ? DefaultVocabularyPath() : options.vocabulary;
  if (!std::filesystem::exists(file))
    return NotFound(file.string() + ": vocabulary not found (--vocabulary FILE, or --loop_closure off; "
                    "docs/tools/vio_run.md trains one)");
  Stopwatch watch;
  auto loop = std::make_unique<VioLoopClosure>();
  SEMSLAM_ASSIGN_OR_RETURN(loop->vocabulary, Vocabulary::Load(file));
  summary->vocabulary_load_ms = watch.ElapsedSeconds() * 1e3;
  summary->vocabulary = file.string();
  summary->vocabulary_words = loop->vocabulary.num_words();
  summary->loop_closure = true;
  loop->detector = std::make_unique<LoopDetector>(&loop->vocabulary, options.loop, camera);
  return loop;
}

bool VioTracked(TrackingState s) {
  return s == TrackingState::kTracking || s == TrackingState::kReinitialized || s == TrackingState::kInertial ||
         s == TrackingState::kRecovered;
}

// One tracked keyframe into the detector (its ORB features from the frame's grey image and depth).
void FeedLoopClosure(const FrameResult& r, size_t result_index, const FrameInputs& in, const Camera& camera,
                     const VioRunOptions& options, VioLoopClosure* loop, VioSummary* summary) {
  if (loop == nullptr || !r.is_keyframe || !VioTracked(r.state)) return;
  Stopwatch watch;
  LoopFeatures features =
      ExtractLoopFeatures(in.gray, in.depth, camera, options.loop.orb, in.mask.empty() ? nullptr : &in.mask);
  summary->loop_features_ms += watch.ElapsedSeconds() * 1e3;
  const size_t id = loop->result_index.size();
  loop->result_index.push_back(result_index);
  if (r.state == TrackingState::kReinitialized && id > 0) {
    loop->segment_starts.push_back(id);
    loop->relocalizing = true;
    loop->relocalization_tries = 0;
  }
  std::optional<LoopConstraint> accepted;
  if (loop->relocalizing && loop->relocalization_tries < kRelocalizationKeyframes) {
    ++loop->relocalization_tries;
    accepted = loop->detector->AddRelocalizationKeyframe(r.t_ns, std::move(features), loop->segment_starts.back());
    if (accepted) {
      loop->relocalizing = false;
      ++summary->relocalizations;
    }
  } else {
    accepted = loop->detector->AddKeyframe(r.t_ns, std::move(features));
  }
  if (accepted) loop->loops.push_back(*accepted);
}

// Pose graph over the detector's keyframes; every frame takes the correction of the last graph
// keyframe at or before it. Returns each accepted loop's query-keyframe correction.
Expected<std::vector<Rigid3d>> CloseLoops(VioLoopClosure* loop, const VioRunOptions& options,
                                          std::vector<Rigid3d>* poses, VioSummary* summary) {
  summary->loop_stats = loop->detector->stats();
  std::vector<Rigid3d> corrections(loop->loops.size(), Rigid3d::Identity());
  if (loop->loops.empty()) return corrections;
  std::vector<Rigid3d> keyframes;
  for (size_t i : loop->result_index) keyframes.push_back((*poses)[i]);
  std::optional<Eigen::Vector3d> gravity;
  if (summary->imu_initialization.initialized) gravity = summary->imu_initialization.result.gravity_world;
  Stopwatch watch;
  SEMSLAM_ASSIGN_OR_RETURN(PoseGraphResult graph,
                           OptimizePoseGraph(keyframes, loop->loops, gravity, options.pose_graph, loop->segment_starts));
  summary->pose_graph_ms = watch.ElapsedSeconds() * 1e3;
  summary->pose_graph_iterations = graph.iterations;
  summary->pose_graph_4dof = gravity.has_value();
  std::vector<Rigid3d> kf_correction(keyframes.size());
  for (size_t k = 0; k < keyframes.size(); ++k)
    kf_correction[k] = graph.world_from_keyframe[k] * keyframes[k].Inverse();
  size_t k = 0;
  for (size_t f = 0; f < poses->size(); ++f) {
    while (k < loop->result_index.size() && loop->result_index[k] <= f) ++k;
    if (k > 0) (*poses)[f] = kf_correction[k - 1] * (*poses)[f];
  }
  for (size_t l = 0; l < loop->loops.size(); ++l) corrections[l] = kf_correction[loop->loops[l].query];
  return corrections;
}

// loops.txt: one accepted loop a line (docs/tools/vio_run.md).
Status WriteLoops(const std::filesystem::path& file, const VioLoopClosure* loop,
                  const std::vector<FrameResult>& results, const std::vector<Rigid3d>& corrections) {
  return AtomicWrite(file, [&](std::ostream& os) {
    os << "# query_t match_t query_index match_index inliers score correction_m correction_deg\n";
    if (loop == nullptr) return Status::Ok();
    for (size_t l = 0; l < loop->loops.size(); ++l) {
      const LoopConstraint& c = loop->loops[l];
      const FrameResult& q = results[loop->result_index[c.query]];
      const FrameResult& m = results[loop->result_index[c.match]];
      const double deg = Eigen::AngleAxisd(corrections[l].rotation).angle() * 180.0 / M_PI;
      os << FormatNsAsSeconds(q.t_ns, 6) << ' ' << FormatNsAsSeconds(m.t_ns, 6) << ' ' << q.index << ' ' << m.index
         << ' ' << c.inliers << ' ' << c.score << ' ' << corrections[l].translation.norm() << ' ' << deg << '\n';
    }
    return Status::Ok();
  });
}

}  // namespace

std::filesystem::path DefaultVocabularyPath() { return SEMSLAM_VIO_DEFAULT_VOCABULARY; }

Expected<VioSummary> RunVio(const VioRunOptions& input_options) {
  VioRunOptions options = input_options;
  options.odometry.pose.depth_noise = options.odometry.window.depth_noise;
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  datasets::OpenOptions open;
  open.layout = options.layout;
  open.skip_bad_frames = options.skip_bad_frames;
  SEMSLAM_ASSIGN_OR_RETURN(auto source, datasets::OpenDataset(options.dataset, open));
  SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(options.out_dir));
  if (source->size() == 0) return FailedPrecondition(options.dataset.string() + ": dataset has no frames");
  SEMSLAM_ASSIGN_OR_RETURN(const std::vector<size_t> frames,
                           datasets::SelectFrameIndices({options.first_frame, options.stride, options.max_frames},
                                                        source->size(), options.dataset.string()));
  const size_t n = frames.size();

  VioSummary summary;
  summary.skipped_frames = source->skipped_frames();
  DepthSetup depth_setup = ResolveDepth(*source, &options, &summary);
  if (const auto noise = source->imu_noise()) options.odometry.imu.preintegration.noise = *noise;
  DynamicMasks dynamic;
  dynamic.classes = options.dynamic_classes;
  if (!options.labels_dir.empty()) {
    SEMSLAM_ASSIGN_OR_RETURN(dynamic.folder, io::SegmentationFolderReader::Open(options.labels_dir));
    // Default classes: "dynamic" where the folder's label set has it (map_objects' dynamic/
    // masks), else person.
    if (dynamic.classes.empty()) {
      const Expected<LabelSet> set = dynamic.folder->ReadLabelSet();
      const LabelInfo* d = set.ok() ? set->FindByName("dynamic") : nullptr;
      dynamic.classes.push_back(d != nullptr ? d->id : indoor::kPerson);
    }
  }

  RgbdOdometry odometry(options.odometry, depth_setup.camera);
  SEMSLAM_RETURN_IF_ERROR(SetupImu(*source, options, &odometry, &summary));
  SEMSLAM_ASSIGN_OR_RETURN(std::unique_ptr<VioLoopClosure> loop, SetupLoopClosure(options, depth_setup.camera, &summary));
  std::vector<FrameResult> results;
  results.reserve(n);
  datasets::ReadOptions read;
  read.color = true;
  read.gray = true;
  read.depth = source->has_depth();
  read.imu = false;  // the whole stream is read once (SetupImu)
  Progress progress("vio", n, options.progress ? options.progress : SilentProgress());
  TimingStats timings;
  for (size_t i : frames) {
    SEMSLAM_ASSIGN_OR_RETURN(FrameInputs in,
                             ReadFrameInputs(*source, i, read, &depth_setup, options, dynamic, &summary));
    FrameResult r = odometry.Process(i, in.t_ns, in.gray, in.depth, in.mask.empty() ? nullptr : &in.mask);
    timings.Add("frontend", r.frontend_ms);
    timings.Add("tracking", r.tracking_ms);
    if (r.is_keyframe) timings.Add("backend", r.backend_ms);
    timings.Add("total", r.frontend_ms + r.tracking_ms + r.backend_ms);
    results.push_back(r);
    FeedLoopClosure(r, results.size() - 1, in, depth_setup.camera, options, loop.get(), &summary);
    if (!progress.Step()) return Status(StatusCode::kCancelled, "vio: cancelled");
  }
  SEMSLAM_RETURN_IF_ERROR(Summarize(results, timings, options, &summary));
  summary.imu_initialization = odometry.imu_initialization();
  if (summary.imu_initialization.initialized)
    summary.imu_initialization_time_s = 1e-9 * static_cast<double>(summary.imu_initialization.t_ns - results.front().t_ns);
  std::vector<Rigid3d> poses = odometry.FinalPoses();
  std::vector<Rigid3d> corrections;
  if (loop) {
    SEMSLAM_ASSIGN_OR_RETURN(corrections, CloseLoops(loop.get(), options, &poses, &summary));
  }
  SEMSLAM_RETURN_IF_ERROR(WriteLoops(options.out_dir / "loops.txt", loop.get(), results, corrections));
  SEMSLAM_RETURN_IF_ERROR(WriteOutputs(results, std::move(poses), depth_setup.depth_frame, options, summary));
  return summary;
}

}  // namespace semslam::vio
