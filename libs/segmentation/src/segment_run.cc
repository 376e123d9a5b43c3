#include "semslam/segmentation/segment_run.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>


#include "semslam/core/file_util.h"
#include "semslam/core/logging.h"
#include "semslam/core/trajectory.h"
#include "semslam/datasets/frame_source.h"
#include "semslam/io/image_io.h"
#include "semslam/io/segmentation_folder.h"

namespace semslam::segmentation {
namespace fs = std::filesystem;

Status SegmentRunOptions::Check() const {
  if (images_dir.empty() == dataset.empty()) return InvalidArgument("give exactly one of --images DIR or --dataset PATH");
  if (model_config.empty()) return InvalidArgument("--model_config FILE is required");
  if (out.empty()) return InvalidArgument("--out DIR is required");
  if (stride < 1) return InvalidArgument("--stride must be >= 1");
  if (topk < 0 || topk > 16) return InvalidArgument("--topk must be in [0, 16]");
  static const std::set<std::string> kGravity{"auto", "dataset", "imu", "planes"};
  if (!kGravity.count(gravity)) return InvalidArgument("--gravity must be auto, dataset, imu or planes, got '" + gravity + "'");
  if (!images_dir.empty() && (temporal_refinement))
    return InvalidArgument("--temporal_refinement needs --dataset (depth and poses)");
  SEMSLAM_RETURN_IF_ERROR(backend.Check());
  SEMSLAM_RETURN_IF_ERROR(structure.Check());
  SEMSLAM_RETURN_IF_ERROR(merge.Check());
  SEMSLAM_RETURN_IF_ERROR(instances.Check());
  SEMSLAM_RETURN_IF_ERROR(temporal.Check());
  SEMSLAM_RETURN_IF_ERROR(crf.Check());
  return Status::Ok();
}

namespace {

struct FrameRef {
  size_t index = 0;  // dataset index or image list position
  std::string name;
  int64_t t_ns = 0;
  bool has_stamp = false;
  fs::path image;  // images mode
};

Expected<std::vector<FrameRef>> ListImages(const fs::path& dir) {
  if (!fs::is_directory(dir)) return NotFound("image folder " + dir.string() + " does not exist");
  static const std::set<std::string> kExt{".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".ppm"};
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (kExt.count(ext)) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) return NotFound("image folder " + dir.string() + " holds no .png/.jpg images");
  std::vector<FrameRef> out;
  std::map<std::string, fs::path> seen;
  for (size_t i = 0; i < files.size(); ++i) {
    FrameRef r;
    r.index = i;
    r.name = files[i].stem().string();
    r.image = files[i];
    if (seen.count(r.name))
      return InvalidArgument("images " + seen[r.name].string() + " and " + files[i].string() +
                             " share the stem '" + r.name + "' (outputs are named by stem)");
    seen[r.name] = files[i];
    out.push_back(r);
  }
  return out;
}

// Keyframe file: one frame per line (first token): a frame name, an index, or a stamp in
// seconds (TUM-style trajectory lines work). '#' comments allowed.
Expected<std::vector<FrameRef>> SelectKeyframes(const fs::path& path, const std::vector<FrameRef>& all) {
  SEMSLAM_ASSIGN_OR_RETURN(std::string text, ReadFileToString(path));
  std::map<std::string, size_t> by_name;
  for (size_t i = 0; i < all.size(); ++i) by_name[all[i].name] = i;
  std::set<size_t> chosen;
  long line_no = 0;
  for (const std::string& raw : SplitString(text, '\n')) {
    ++line_no;
    const auto tokens = SplitWhitespace(raw);
    if (tokens.empty() || tokens[0][0] == '#') continue;
    std::string tok = tokens[0];
    if (!tok.empty() && tok.back() == ',') tok.pop_back();
    if (auto it = by_name.find(fs::path(tok).stem().string()); it != by_name.end()) {
      chosen.insert(it->second);
      continue;
    }
    int64_t idx = 0;
    if (tok.find('.') == std::string::npos && ParseInt64(tok, &idx)) {
      if (idx < 0 || static_cast<size_t>(idx) >= all.size())
        return ParseError(path.string(), line_no, "frame index " + tok + " is outside [0, " + std::to_string(all.size()) + ")");
      chosen.insert(static_cast<size_t>(idx));
      continue;
    }
    auto t = ParseSecondsToNs(tok);
    bool found = false;
    if (t.ok()) {
      for (size_t i = 0; i < all.size() && !found; ++i)
        if (all[i].has_stamp && std::llabs(all[i].t_ns - *t) <= 500000) {  // 0.5 ms
          chosen.insert(i);
          found = true;
        }
    }
    if (!found) return ParseError(path.string(), line_no, "'" + tok + "' is no frame name, index or stamp of the input");
  }
  std::vector<FrameRef> out;
  for (size_t i : chosen) out.push_back(all[i]);
  if (out.empty()) return ParseError(path.string(), 0, "no keyframes listed");
  return out;
}

// The run's inputs: the model and the frames to segment.
struct SegmentInputs {
  ModelConfig config;
  std::unique_ptr<Model> model;
  bool segmentation = true;
  std::unique_ptr<datasets::FrameSource> source;  // null in images mode
  std::vector<FrameRef> frames;
  bool need_depth = false;
  bool detection_labels = false;  // detection model with a label map: labels/ + confidence/ from the detections
  std::optional<Eigen::Vector3d> gravity_world;  // unit, from the dataset
};

// Frames of the image folder or the dataset, then the keyframe file / stride / max_frames.
Status ListFrames(const SegmentRunOptions& options, SegmentInputs* in, SegmentRunSummary* summary) {
  if (!options.images_dir.empty()) {
    SEMSLAM_ASSIGN_OR_RETURN(in->frames, ListImages(options.images_dir));
    summary->source = "images";
  } else {
    datasets::OpenOptions open;
    open.layout = options.dataset_layout;
    open.skip_bad_frames = options.skip_bad_frames;
    SEMSLAM_ASSIGN_OR_RETURN(in->source, datasets::OpenDataset(options.dataset, open));
    summary->source = in->source->layout();
    summary->skipped_frames = in->source->skipped_frames();
    for (size_t i = 0; i < in->source->size(); ++i)
      in->frames.push_back(FrameRef{i, in->source->frame_name(i), in->source->stamp(i), true, {}});
    if (in->frames.empty()) return FailedPrecondition(options.dataset.string() + ": the dataset has no frames");
  }
  if (!options.keyframes.empty()) {
    SEMSLAM_ASSIGN_OR_RETURN(in->frames, SelectKeyframes(options.keyframes, in->frames));
  } else if (options.stride > 1) {
    std::vector<FrameRef> kept;
    for (size_t i = 0; i < in->frames.size(); i += options.stride) kept.push_back(in->frames[i]);
    in->frames.swap(kept);
  }
  if (options.max_frames > 0 && in->frames.size() > options.max_frames) in->frames.resize(options.max_frames);
  return Status::Ok();
}

// Model, frames, whether depth is needed, the dataset's gravity; warnings about what is missing.
Expected<SegmentInputs> OpenInputs(const SegmentRunOptions& options, SegmentRunSummary* summary) {
  SegmentInputs in;
  const fs::path models_root = options.models_root.empty() ? DefaultModelsRoot() : options.models_root;
  SEMSLAM_ASSIGN_OR_RETURN(in.config, LoadModelConfig(options.model_config, models_root));
  if (options.indoor && in.config.indoor_map.empty())
    return InvalidArgument(options.model_config.string() + ": --indoor needs a 'label_map' into the indoor label set");
  SEMSLAM_ASSIGN_OR_RETURN(in.model, CreateModel(in.config, options.backend));
  in.segmentation = in.config.task == ModelTask::kSegmentation;
  summary->model_name = in.config.name;
  summary->task = ModelTaskName(in.config.task);
  SEMSLAM_RETURN_IF_ERROR(ListFrames(options, &in, summary));

  const datasets::FrameSource* source = in.source.get();
  // Detection models read depth for instance masks and for their labels/ (detection masks, structure).
  in.need_depth = source && source->has_depth() &&
                  ((in.segmentation && (options.indoor || options.temporal_refinement)) || !in.segmentation);
  in.detection_labels = !in.segmentation && !in.config.indoor_map.empty();
  if (!in.segmentation && !in.detection_labels)
    summary->warnings.push_back(options.model_config.string() +
                                ": no 'label_map' into the indoor label set: detections are written without labels/");
  if (source && source->gravity_world()) in.gravity_world = source->gravity_world()->normalized();
  if (options.gravity == "dataset" && in.segmentation && options.indoor && !in.gravity_world)
    return FailedPrecondition("--gravity dataset: " + options.dataset.string() +
                              " provides no gravity direction (nor gravity-direction.txt)");
  if (options.indoor && !in.need_depth)
    summary->warnings.push_back("--indoor without depth: network classes mapped to indoor ids, no structure classes");
  if (source && !source->depth_registered_to_color() && in.need_depth)
    summary->warnings.push_back(source->layout() +
                                " depth is not registered to colour: structure labels and instance masks are "
                                "approximate at object boundaries");
  return in;
}

// The segmentation folder (labels/, confidence/, topk/, labels.csv or instances/, manifest).
Expected<io::SegmentationFolderWriter> CreateOutputs(const SegmentRunOptions& options, const SegmentInputs& in,
                                                     LabelSet* label_set) {
  io::SegmentationManifest manifest;
  manifest.model = in.config.name;
  manifest.task = in.segmentation ? "segmentation" : "detection";
  manifest.indoor_ids = in.segmentation && options.indoor;
  manifest.topk = in.segmentation ? options.topk : 0;
  manifest.confidence = (in.segmentation || in.detection_labels) && options.confidence;
  manifest.instances = !in.segmentation && in.need_depth && options.instance_masks;
  manifest.labels = in.detection_labels;
  if (in.detection_labels) manifest.indoor_ids = true;
  *label_set = options.indoor || in.detection_labels ? IndoorLabelSet() : in.config.ModelLabelSet();
  SEMSLAM_ASSIGN_OR_RETURN(io::SegmentationFolderWriter writer,
                           io::SegmentationFolderWriter::Create(options.out, manifest, *label_set));
  if (options.overlay) SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(options.out / "overlay"));
  return writer;
}

// A grey image replicated into RGB (empty for an empty image).
ColorImage SegmentRgbOfGray(const GrayImage& gray) {
  if (gray.empty()) return ColorImage();
  ColorImage rgb(gray.width(), gray.height(), 3);
  for (size_t i = 0; i < gray.num_pixels(); ++i)
    for (int c = 0; c < 3; ++c) rgb.data()[3 * i + c] = gray.data()[i];
  return rgb;
}

// One frame's colour image (a grey dataset's frames replicated into RGB) and, from a dataset, the
// rest of the frame.
Status ReadFrame(const SegmentInputs& in, const FrameRef& ref, const datasets::ReadOptions& read, ColorImage* rgb,
                 RgbdFrame* frame) {
  if (in.source) {
    SEMSLAM_ASSIGN_OR_RETURN(*frame, in.source->Read(ref.index, read));
    *rgb = std::move(frame->color);
    if (rgb->empty()) *rgb = SegmentRgbOfGray(frame->gray);
  } else {
    SEMSLAM_ASSIGN_OR_RETURN(*rgb, io::ReadColorImage(ref.image));
  }
  if (rgb->empty()) return FailedPrecondition("frame " + ref.name + " has no colour or grey image");
  return Status::Ok();
}

// Gravity in the camera frame for the structure labeller, and what it came from ("dataset":
// dataset gravity with the GT pose, "imu": mean accelerometer, "planes": none, estimated).
Expected<std::optional<Eigen::Vector3d>> GravityInCamera(const SegmentRunOptions& options, const SegmentInputs& in,
                                                         const FrameRef& ref, const RgbdFrame& frame,
                                                         std::string* used) {
  std::optional<Eigen::Vector3d> g_cam;
  *used = "planes";
  if (options.gravity != "planes" && options.gravity != "imu" && in.gravity_world && frame.gt_world_from_cam) {
    g_cam = frame.gt_world_from_cam->rotation.inverse() * *in.gravity_world;
    *used = "dataset";
  }
  if (!g_cam && options.gravity != "planes" && options.gravity != "dataset" && !frame.imu.empty() &&
      in.source->imu_from_cam()) {
    Eigen::Vector3d accel = Eigen::Vector3d::Zero();
    for (const ImuSample& s : frame.imu) accel += s.accel_m_s2;
    if (accel.norm() > 1e-6) {
      // At rest the accelerometer measures the reaction to gravity: "up" in the IMU frame.
      g_cam = -(in.source->imu_from_cam()->rotation.inverse() * accel.normalized());
      *used = "imu";
    }
  }
  if (!g_cam && options.gravity == "dataset")
    return FailedPrecondition("frame " + ref.name + ": --gravity dataset needs a ground-truth pose");
  if (!g_cam && options.gravity == "imu")
    return FailedPrecondition("frame " + ref.name + ": --gravity imu needs IMU samples and imu_from_cam");
  return g_cam;
}

// State carried across the frames of one run.
struct SegmentRunState {
  TimingStats stats;
  std::map<std::string, size_t> gravity_used;
  TemporalRefiner temporal;
  io::SegmentationDetections detections;
};

// Floor / wall / ceiling of a frame from its depth (--indoor); empty without depth.
Expected<LabelImage> StructureLabels(const SegmentRunOptions& options, const SegmentInputs& in, const FrameRef& ref,
                                     const RgbdFrame& frame, SegmentRunState* state) {
  if (!options.indoor || !in.need_depth || frame.depth.empty()) return LabelImage();
  ScopedTimer t(&state->stats, "structure");
  std::string used;
  SEMSLAM_ASSIGN_OR_RETURN(std::optional<Eigen::Vector3d> g_cam, GravityInCamera(options, in, ref, frame, &used));
  ++state->gravity_used[used];
  Camera depth_camera = frame.camera;
  auto st = LabelStructure(frame.depth, depth_camera, g_cam, options.structure);
  if (!st.ok()) return st.status().WithContext("frame " + ref.name);
  return std::move(st->labels);
}

// A segmentation model's labels and confidence of one frame (network, indoor merge, temporal
// refinement): seg->labels and seg->confidence as segment writes them, seg->topk_* as the model gave.
Status ComputeSegmentLabels(const SegmentRunOptions& options, const SegmentInputs& in, const FrameRef& ref,
                            const ColorImage& rgb, const RgbdFrame& frame, SegmentRunState* state,
                            SegmentationOutput* seg) {
  TimingStats& stats = state->stats;
  StageTimes times;
  SEMSLAM_ASSIGN_OR_RETURN(*seg, in.model->Segment(rgb, options.topk, &times));
  stats.Add("preprocess", times.pre_ms);
  stats.Add("inference", times.infer_ms);
  stats.Add("postprocess", times.post_ms);
  const bool have_depth = in.need_depth && !frame.depth.empty();
  if (options.indoor) {
    SEMSLAM_ASSIGN_OR_RETURN(LabelImage structure, StructureLabels(options, in, ref, frame, state));
    ScopedTimer t(&stats, "merge");
    SEMSLAM_ASSIGN_OR_RETURN(seg->labels,
                             MergeIndoor(seg->labels, in.config.indoor_map, structure, options.merge, &seg->confidence));
  }
  if (options.temporal_refinement && have_depth && frame.gt_world_from_cam &&
      frame.depth.width() == seg->labels.width() && frame.depth.height() == seg->labels.height()) {
    ScopedTimer t(&stats, "temporal");
    Camera cam = frame.camera;
    SEMSLAM_RETURN_IF_ERROR(
        state->temporal.Update(&seg->labels, &seg->confidence, frame.depth, cam, *frame.gt_world_from_cam));
  }
  return Status::Ok();
}

// Segmentation models: labels (+ indoor merge, temporal refinement), confidence, top-k, overlay.
Status SegmentFrame(const SegmentRunOptions& options, const SegmentInputs& in, const io::SegmentationFolderWriter& out,
                    const LabelSet& label_set, const FrameRef& ref, const ColorImage& rgb, const RgbdFrame& frame,
                    SegmentRunState* state) {
  SegmentationOutput seg;
  SEMSLAM_RETURN_IF_ERROR(ComputeSegmentLabels(options, in, ref, rgb, frame, state, &seg));
  ScopedTimer t(&state->stats, "write");
  SEMSLAM_RETURN_IF_ERROR(out.WriteLabels(ref.name, seg.labels));
  if (options.confidence) SEMSLAM_RETURN_IF_ERROR(out.WriteConfidence(ref.name, seg.confidence));
  if (options.topk > 0) SEMSLAM_RETURN_IF_ERROR(out.WriteTopk(ref.name, seg.topk_ids, seg.topk_probs));
  if (options.overlay)
    SEMSLAM_RETURN_IF_ERROR(
        io::WriteColorImage(options.out / "overlay" / (ref.name + ".jpg"), ColorOverlay(rgb, seg.labels, label_set)));
  return Status::Ok();
}

// The object CRF's refined class distributions of one frame's detections (empty without CRF).
Expected<std::vector<std::vector<double>>> RefineDetections(const std::vector<Detection>& dets,
                                                            const std::optional<CooccurrenceMatrix>& cooccurrence,
                                                            const SegmentRunOptions& options, TimingStats* stats) {
  std::vector<std::vector<double>> refined;
  if (!cooccurrence || dets.empty()) return refined;
  ScopedTimer t(stats, "object_crf");
  std::vector<std::vector<double>> probs;
  for (const Detection& d : dets) {
    std::vector<double> p(d.class_scores.begin(), d.class_scores.end());
    double sum = 0;
    for (double v : p) sum += std::max(v, 0.0);
    for (double& v : p) v = sum > 0 ? std::max(v, 0.0) / sum : 1.0 / p.size();
    probs.push_back(std::move(p));
  }
  SEMSLAM_ASSIGN_OR_RETURN(refined, RefineObjectsMeanField(probs, *cooccurrence, options.crf));
  return refined;
}

// One frame's entry of detections.json.
io::SegmentationFrameDetections FrameDetections(const ModelConfig& config, const FrameRef& ref,
                                                const std::vector<Detection>& dets,
                                                const std::vector<std::vector<double>>& refined) {
  io::SegmentationFrameDetections f;
  f.key = ref.has_stamp ? FormatNsAsSeconds(ref.t_ns, 6) : ref.name;
  f.name = ref.name;
  if (ref.has_stamp) f.t_ns = ref.t_ns;
  for (size_t i = 0; i < dets.size(); ++i) {
    const Detection& d = dets[i];
    io::SegmentationDetection j;
    j.class_id = d.class_id;
    j.class_name = config.class_names[d.class_id];
    if (!config.indoor_map.empty()) j.indoor_id = config.indoor_map[d.class_id];
    j.score = d.score;
    j.box[0] = d.x0;
    j.box[1] = d.y0;
    j.box[2] = d.x1;
    j.box[3] = d.y1;
    j.instance = static_cast<int64_t>(i + 1);
    if (!refined.empty()) {
      const auto& q = refined[i];
      const size_t best = std::max_element(q.begin(), q.end()) - q.begin();
      j.crf_class_id = static_cast<int>(best);
      j.crf_class_name = config.class_names[best];
      j.crf_probability = q[best];
    }
    f.detections.push_back(std::move(j));
  }
  return f;
}

// Detection models: boxes (+ CRF) into detections.json, instance masks from depth, overlay.
Status DetectFrame(const SegmentRunOptions& options, const SegmentInputs& in, const io::SegmentationFolderWriter& out,
                   const std::optional<CooccurrenceMatrix>& cooccurrence, const FrameRef& ref, const ColorImage& rgb,
                   const RgbdFrame& frame, SegmentRunState* state, SegmentRunSummary* summary) {
  StageTimes times;
  SEMSLAM_ASSIGN_OR_RETURN(std::vector<Detection> dets, in.model->Detect(rgb, &times));
  state->stats.Add("preprocess", times.pre_ms);
  state->stats.Add("inference", times.infer_ms);
  state->stats.Add("postprocess", times.post_ms);
  SEMSLAM_ASSIGN_OR_RETURN(std::vector<std::vector<double>> refined,
                           RefineDetections(dets, cooccurrence, options, &state->stats));
  summary->detections += dets.size();
  state->detections.frames.push_back(FrameDetections(in.config, ref, dets, refined));
  LabelImage inst;
  if (in.need_depth && !frame.depth.empty()) {
    ScopedTimer t(&state->stats, "instances");
    SEMSLAM_ASSIGN_OR_RETURN(inst, InstanceMasksFromDepth(frame.depth, rgb.width(), rgb.height(), dets, options.instances));
    if (out.manifest().instances) SEMSLAM_RETURN_IF_ERROR(out.WriteInstances(ref.name, inst));
  }
  DetectionLabels labels;
  if (in.detection_labels) {
    SEMSLAM_ASSIGN_OR_RETURN(LabelImage structure, StructureLabels(options, in, ref, frame, state));
    ScopedTimer t(&state->stats, "labels");
    SEMSLAM_ASSIGN_OR_RETURN(labels, RasterizeDetections(dets, in.config.indoor_map, inst, rgb.width(), rgb.height(),
                                                         structure, options.merge));
    SEMSLAM_RETURN_IF_ERROR(out.WriteLabels(ref.name, labels.labels));
    if (out.manifest().confidence) SEMSLAM_RETURN_IF_ERROR(out.WriteConfidence(ref.name, labels.confidence));
  }
  if (options.overlay)
    SEMSLAM_RETURN_IF_ERROR(io::WriteColorImage(
        options.out / "overlay" / (ref.name + ".jpg"),
        DetectionOverlay(rgb, labels.labels, IndoorLabelSet(), dets, in.config.class_names, in.config.ModelLabelSet())));
  return Status::Ok();
}

// Timings and gravity sources into the summary (replacing what it had).
void StatsIntoSummary(const SegmentRunState& state, SegmentRunSummary* summary) {
  summary->stages.clear();
  summary->timings.clear();
  summary->gravity_source.clear();
  for (const std::string& stage : state.stats.Stages()) {
    summary->stages.push_back(stage);
    summary->timings.push_back(state.stats.Summary(stage));
  }
  for (const auto& [k, n] : state.gravity_used)
    summary->gravity_source += (summary->gravity_source.empty() ? "" : ", ") + k + " x" + std::to_string(n);
}

// Timings, gravity sources and warnings into the summary.
void FinishSummary(const SegmentRunState& state, SegmentRunSummary* summary) {
  StatsIntoSummary(state, summary);
  for (const std::string& w : summary->warnings) SEMSLAM_LOG_WARN("{}", w);
}

}  // namespace

Expected<SegmentRunSummary> RunSegment(const SegmentRunOptions& options) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  SegmentRunSummary summary;
  SEMSLAM_ASSIGN_OR_RETURN(SegmentInputs in, OpenInputs(options, &summary));
  LabelSet label_set;
  SEMSLAM_ASSIGN_OR_RETURN(io::SegmentationFolderWriter out, CreateOutputs(options, in, &label_set));

  std::optional<CooccurrenceMatrix> cooccurrence;
  if (!in.segmentation && options.object_crf) {
    if (options.cooccurrence.empty())
      return InvalidArgument("--object_crf needs --cooccurrence FILE (C x C class co-occurrence counts)");
    SEMSLAM_ASSIGN_OR_RETURN(cooccurrence, CooccurrenceMatrix::ReadCsv(options.cooccurrence, in.config.num_classes()));
  }

  SegmentRunState state{TimingStats(), {}, TemporalRefiner(options.temporal), {}};
  state.detections.model = in.config.name;
  state.detections.classes = in.config.class_names;
  state.detections.indoor_ids.assign(in.config.indoor_map.begin(), in.config.indoor_map.end());
  Progress progress("segment " + in.config.name, in.frames.size(),
                    options.progress ? options.progress : LogProgress());
  datasets::ReadOptions read;
  read.depth = in.need_depth;
  read.imu = options.indoor && (options.gravity == "auto" || options.gravity == "imu");

  for (const FrameRef& ref : in.frames) {
    Stopwatch frame_watch;
    ColorImage rgb;
    RgbdFrame frame;
    {
      ScopedTimer t(&state.stats, "read");
      SEMSLAM_RETURN_IF_ERROR(ReadFrame(in, ref, read, &rgb, &frame));
    }
    if (in.segmentation) {
      SEMSLAM_RETURN_IF_ERROR(SegmentFrame(options, in, out, label_set, ref, rgb, frame, &state));
    } else {
      SEMSLAM_RETURN_IF_ERROR(DetectFrame(options, in, out, cooccurrence, ref, rgb, frame, &state, &summary));
    }
    state.stats.Add("frame_total", frame_watch.ElapsedMs());
    ++summary.frames;
    if (!progress.Step())
      return Status(StatusCode::kCancelled, "segment cancelled after " + std::to_string(summary.frames) + " frames");
  }
  if (!in.segmentation) SEMSLAM_RETURN_IF_ERROR(out.WriteDetections(state.detections));
  FinishSummary(state, &summary);
  return summary;
}

struct FrameSegmenter::Impl {
  SegmentRunOptions options;
  SegmentInputs in;
  SegmentRunSummary summary;
  SegmentRunState state{TimingStats(), {}, TemporalRefiner(TemporalOptions()), {}};
  LabelSet label_set;
};

FrameSegmenter::FrameSegmenter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FrameSegmenter::~FrameSegmenter() = default;

Expected<std::unique_ptr<FrameSegmenter>> FrameSegmenter::Create(const SegmentRunOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  impl->options.topk = 0;
  impl->options.overlay = false;
  if (impl->options.out.empty()) impl->options.out = "(in process)";  // Check() wants one; nothing is written
  SEMSLAM_RETURN_IF_ERROR(impl->options.Check());
  SEMSLAM_ASSIGN_OR_RETURN(impl->in, OpenInputs(impl->options, &impl->summary));
  if (!impl->in.segmentation)
    return InvalidArgument(options.model_config.string() + ": a " + impl->summary.task +
                           " model; in-process segmentation (semantic_map) takes segmentation models only (run "
                           "segment, then fuse_tsdf --labels)");
  impl->state.temporal = TemporalRefiner(impl->options.temporal);
  impl->label_set = impl->options.indoor ? IndoorLabelSet() : impl->in.config.ModelLabelSet();
  return std::unique_ptr<FrameSegmenter>(new FrameSegmenter(std::move(impl)));
}

Status FrameSegmenter::Segment(const RgbdFrame& frame, LabelImage* labels, ConfidenceImage* confidence) {
  Impl& m = *impl_;
  Stopwatch frame_watch;
  ColorImage gray_rgb;
  if (frame.color.empty()) gray_rgb = SegmentRgbOfGray(frame.gray);
  const ColorImage& rgb = frame.color.empty() ? gray_rgb : frame.color;
  if (rgb.empty()) return FailedPrecondition("frame " + frame.name + " has no colour or grey image");
  FrameRef ref;
  ref.name = frame.name;
  SegmentationOutput seg;
  SEMSLAM_RETURN_IF_ERROR(ComputeSegmentLabels(m.options, m.in, ref, rgb, frame, &m.state, &seg));
  *labels = std::move(seg.labels);
  if (m.options.confidence) {
    *confidence = std::move(seg.confidence);  // as confidence/ stores it
    for (float& p : confidence->buffer()) p = io::DecodeProbability(io::EncodeProbability(p));
  } else {
    *confidence = ConfidenceImage();
  }
  m.state.stats.Add("frame_total", frame_watch.ElapsedMs());
  ++m.summary.frames;
  return Status::Ok();
}

const LabelSet& FrameSegmenter::label_set() const { return impl_->label_set; }
bool FrameSegmenter::needs_depth() const { return impl_->in.need_depth; }
bool FrameSegmenter::needs_imu() const {
  return impl_->options.indoor && (impl_->options.gravity == "auto" || impl_->options.gravity == "imu");
}

SegmentRunSummary FrameSegmenter::Summary() const {
  SegmentRunSummary s = impl_->summary;
  StatsIntoSummary(impl_->state, &s);
  return s;
}


}  // namespace semslam::segmentation
