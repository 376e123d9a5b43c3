#include "semslam/eval/reconstruction_eval.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

#include "json_finite.h"
#include "semslam/core/file_util.h"
#include "semslam/core/logging.h"
#include "semslam/core/timer.h"
#include "semslam/eval/reconstruction_distance.h"
#include "semslam/io/label_map.h"
#include "semslam/io/ply.h"
#include "semslam/io/table.h"
#include "number_text.h"

namespace semslam::eval {

const char* SurfaceModeName(SurfaceMode mode) {
  switch (mode) {
    case SurfaceMode::kAuto:
      return "auto";
    case SurfaceMode::kMesh:
      return "mesh";
    case SurfaceMode::kCloud:
      return "cloud";
  }
  return "?";
}

Expected<SurfaceMode> ParseSurfaceMode(const std::string& name) {
  if (name == "auto") return SurfaceMode::kAuto;
  if (name == "mesh") return SurfaceMode::kMesh;
  if (name == "cloud") return SurfaceMode::kCloud;
  return InvalidArgument("unknown surface mode \"" + name + "\" (expected auto, mesh or cloud)");
}

const char* SemanticModeName(SemanticMode mode) {
  switch (mode) {
    case SemanticMode::kAuto:
      return "auto";
    case SemanticMode::kOn:
      return "on";
    case SemanticMode::kOff:
      return "off";
  }
  return "?";
}

Expected<SemanticMode> ParseSemanticMode(const std::string& name) {
  if (name == "auto") return SemanticMode::kAuto;
  if (name == "on") return SemanticMode::kOn;
  if (name == "off") return SemanticMode::kOff;
  return InvalidArgument("unknown semantic mode \"" + name + "\" (expected auto, on or off)");
}

namespace {

Status CheckPositiveList(const std::vector<double>& v, const char* name) {
  for (double x : v)
    if (!(x > 0) || !std::isfinite(x))
      return InvalidArgument(std::string(name) + " must be positive distances in metres");
  return Status::Ok();
}

Status CheckPositive(double v, const char* name) {
  if (!(v > 0) || !std::isfinite(v))
    return InvalidArgument(std::string(name) + " must be a positive distance in metres, got " + std::to_string(v));
  return Status::Ok();
}

}  // namespace

Status ReconstructionEvalOptions::Check() const {
  SEMSLAM_RETURN_IF_ERROR(sampling.Check());
  if (!(voxel_size_m >= 0) || !std::isfinite(voxel_size_m)) return InvalidArgument("voxel size must be >= 0 m");
  if (icp_enabled) SEMSLAM_RETURN_IF_ERROR(icp.Check());
  SEMSLAM_RETURN_IF_ERROR(CheckSimilarity(gt_from_rec).WithContext("gt_from_rec"));
  SEMSLAM_RETURN_IF_ERROR(CheckPositiveList(thresholds_m, "thresholds"));
  SEMSLAM_RETURN_IF_ERROR(CheckPositiveList(eth3d_tolerances_m, "ETH3D tolerances"));
  SEMSLAM_RETURN_IF_ERROR(CheckPositive(tnt_tau_m, "Tanks and Temples tau"));
  SEMSLAM_RETURN_IF_ERROR(CheckPositive(dtu_max_dist_m, "DTU max distance"));
  SEMSLAM_RETURN_IF_ERROR(CheckPositive(atlas_voxel_m, "Atlas voxel size"));
  SEMSLAM_RETURN_IF_ERROR(CheckPositive(atlas_threshold_m, "Atlas threshold"));
  SEMSLAM_RETURN_IF_ERROR(CheckPositive(label_max_dist_m, "label transfer distance"));
  if (observed_mask && !(observed_mask->voxel_size_m() > 0)) return InvalidArgument("observed voxel size must be > 0");
  if (observed_mask) SEMSLAM_RETURN_IF_ERROR(observed_mask->status());
  if (ignore_label > 65535) return InvalidArgument("ignore label must be <= 65535 (or < 0 for none)");
  return Status::Ok();
}

namespace {

bool HasAnyLabels(const Mesh& m, bool as_mesh) { return m.has_labels() || (as_mesh && m.has_face_labels()); }

// Samples of one input (`what` names it in errors): area samples of a mesh or the
// voxel-downsampled cloud.
Expected<PointCloud> MakeSamples(const Mesh& m, bool as_mesh, const ReconstructionEvalOptions& o, uint64_t seed,
                                 const char* what) {
  if (as_mesh) {
    SurfaceSamplingOptions s = o.sampling;
    s.seed = seed;
    auto samples = SampleMeshSurface(m, s);
    if (!samples.ok()) return samples.status().WithContext(what);
    return samples;
  }
  // Non-finite points (e.g. invalid depth written as NaN) are dropped.
  PointCloud cloud;
  for (size_t i = 0; i < m.vertices.size(); ++i) {
    if (!m.vertices[i].allFinite()) continue;
    cloud.vertices.push_back(m.vertices[i]);
    if (m.has_normals()) cloud.normals.push_back(m.normals[i]);
    if (m.has_colors()) cloud.colors.push_back(m.colors[i]);
    if (m.has_labels()) cloud.labels.push_back(m.labels[i]);
  }
  auto down = VoxelDownsample(cloud, o.voxel_size_m);
  if (!down.ok()) return down.status().WithContext(std::string(what) + " (--voxel_size_m)");
  return down;
}

PointCloud Select(const PointCloud& c, const std::vector<bool>& keep) {
  PointCloud out;
  for (size_t i = 0; i < c.vertices.size(); ++i) {
    if (!keep[i]) continue;
    out.vertices.push_back(c.vertices[i]);
    if (c.has_normals()) out.normals.push_back(c.normals[i]);
    if (c.has_colors()) out.colors.push_back(c.colors[i]);
    if (c.has_labels()) out.labels.push_back(c.labels[i]);
  }
  return out;
}

std::vector<bool> CropMask(const PointCloud& c, const ReconstructionEvalOptions& o, const Eigen::Vector3f& gt_min,
                           const Eigen::Vector3f& gt_max) {
  std::vector<bool> keep(c.vertices.size(), true);
  if (o.crop_margin_m >= 0) keep = InsideBox(c.vertices, gt_min, gt_max, o.crop_margin_m);
  if (o.observed_mask)
    for (size_t i = 0; i < keep.size(); ++i) keep[i] = keep[i] && o.observed_mask->Contains(c.vertices[i]);
  return keep;
}

// Label of the reconstruction at the nearest element of a GT -> rec query.
int32_t RecLabelAt(const Mesh& rec, bool rec_is_mesh, const PointCloud& rec_samples, uint32_t nearest,
                   const Eigen::Vector3f& closest) {
  if (!rec_is_mesh) return rec_samples.has_labels() ? rec_samples.labels[nearest] : kNoPrediction;
  if (rec.has_face_labels()) return rec.face_labels[nearest];
  if (!rec.has_labels()) return kNoPrediction;
  const auto& f = rec.faces[nearest];
  int best = 0;
  float best_d = (rec.vertices[f[0]] - closest).squaredNorm();
  for (int k = 1; k < 3; ++k) {
    const float d = (rec.vertices[f[k]] - closest).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = k;
    }
  }
  return rec.labels[f[best]];
}

bool Step(const ReconstructionEvalOptions& o, const std::string& label, size_t done, size_t total,
          const Stopwatch& watch) {
  if (!o.progress) return true;
  ProgressInfo info;
  info.label = label;
  info.done = done;
  info.total = total;
  info.elapsed_s = watch.ElapsedSeconds();
  return o.progress(info);
}

Status Cancelled() { return Status(StatusCode::kCancelled, "cancelled"); }

// How the two inputs are used: as meshes or clouds, and whether semantic metrics are computed.
struct InputModes {
  bool rec_is_mesh = false, gt_is_mesh = false, semantic = false;
};

Expected<InputModes> ResolveModes(const Mesh& rec, const Mesh& gt, const ReconstructionEvalOptions& o) {
  const auto resolve = [](SurfaceMode mode, const Mesh& m, const char* what) -> Expected<bool> {
    if (mode == SurfaceMode::kMesh && m.faces.empty())
      return FailedPrecondition(std::string(what) +
                                " was asked to be used as a mesh (point-to-surface metrics) but has no faces (" +
                                std::to_string(m.vertices.size()) + " vertices, 0 faces)");
    return mode == SurfaceMode::kMesh || (mode == SurfaceMode::kAuto && !m.faces.empty());
  };
  InputModes modes;
  SEMSLAM_ASSIGN_OR_RETURN(modes.rec_is_mesh, resolve(o.rec_mode, rec, "the reconstruction"));
  SEMSLAM_ASSIGN_OR_RETURN(modes.gt_is_mesh, resolve(o.gt_mode, gt, "the ground truth"));
  if (o.semantic != SemanticMode::kOff) {
    const bool rl = HasAnyLabels(rec, modes.rec_is_mesh), gl = HasAnyLabels(gt, modes.gt_is_mesh);
    if (o.semantic == SemanticMode::kOn && !rl)
      return FailedPrecondition("semantic metrics were asked for but the reconstruction has no 'label' property");
    if (o.semantic == SemanticMode::kOn && !gl)
      return FailedPrecondition(
          "semantic metrics were asked for but the ground truth has no 'label' property (per vertex or per face)");
    modes.semantic = rl && gl;
  }
  return modes;
}

// Maps the vertex and face labels of *m through `map` (when given); counts the unmapped ones.
void MapLabels(const std::optional<LabelMapping>& map, Mesh* m, size_t* unmapped) {
  if (!map) return;
  if (m->has_labels()) m->labels = map->Apply(m->labels, 0, unmapped);
  size_t extra = 0;
  if (m->has_face_labels()) m->face_labels = map->Apply(m->face_labels, 0, &extra);
  *unmapped += extra;
}

// Crops both sample sets to the GT box (+ margin) and the observed mask, when asked for.
Status CropSamples(const ReconstructionEvalOptions& o, const Mesh& gt, PointCloud* rec_samples,
                   PointCloud* gt_samples) {
  if (!(o.crop_margin_m >= 0 || o.observed_mask)) return Status::Ok();
  // The GT box is the GT's own bounds.
  Eigen::Vector3f gt_min, gt_max;
  gt.Bounds(&gt_min, &gt_max);
  *rec_samples = Select(*rec_samples, CropMask(*rec_samples, o, gt_min, gt_max));
  *gt_samples = Select(*gt_samples, CropMask(*gt_samples, o, gt_min, gt_max));
  if (rec_samples->vertices.empty())
    return FailedPrecondition(
        "no reconstruction sample is left after cropping to the GT box / observed mask; "
        "check the transform between the reconstruction and the GT");
  if (gt_samples->vertices.empty())
    return FailedPrecondition("no GT sample is left after cropping to the observed mask");
  return Status::Ok();
}

// Accuracy / completeness statistics and the F-scores of the benchmarks that use them.
void ScoreDistances(const std::vector<float>& acc, const std::vector<float>& comp, const ReconstructionEvalOptions& o,
                    ReconstructionEvalResult* res) {
  res->accuracy = SummarizeDistances(acc, o.thresholds_m);
  res->completeness = SummarizeDistances(comp, o.thresholds_m);
  res->tanks_and_temples = ComputePrecisionRecall(acc, comp, o.tnt_tau_m);
  for (double tol : o.eth3d_tolerances_m) {
    const PrecisionRecall pr = ComputePrecisionRecall(acc, comp, tol);
    res->eth3d.push_back({tol, pr.precision, pr.recall, pr.fscore});
  }
  res->dtu.max_dist_m = o.dtu_max_dist_m;
  res->dtu.accuracy = MeanBelow(acc, o.dtu_max_dist_m);
  res->dtu.completeness = MeanBelow(comp, o.dtu_max_dist_m);
  res->dtu.overall = 0.5 * (res->dtu.accuracy + res->dtu.completeness);
}

// ScanNet / Atlas: point sets at atlas_voxel_m, nearest-neighbour both ways.
Expected<AtlasResult> ScoreAtlas(const PointCloud& rec_samples, const PointCloud& gt_samples,
                                 const ReconstructionEvalOptions& o) {
  auto rec_down = VoxelDownsample(rec_samples, o.atlas_voxel_m);
  if (!rec_down.ok()) return rec_down.status().WithContext("the reconstruction samples (--atlas_voxel_m)");
  auto gt_down = VoxelDownsample(gt_samples, o.atlas_voxel_m);
  if (!gt_down.ok()) return gt_down.status().WithContext("the ground-truth samples (--atlas_voxel_m)");
  const PointCloud& rec_pts = *rec_down;
  const PointCloud& gt_pts = *gt_down;
  SEMSLAM_ASSIGN_OR_RETURN(auto gt_tree, SurfaceDistance::Build(gt_pts, SurfaceKind::kCloud));
  SEMSLAM_ASSIGN_OR_RETURN(auto rec_tree, SurfaceDistance::Build(rec_pts, SurfaceKind::kCloud));
  const DistanceQuery a = gt_tree->Query(rec_pts.vertices);
  const DistanceQuery c = rec_tree->Query(gt_pts.vertices);
  const PrecisionRecall pr = ComputePrecisionRecall(a.distances, c.distances, o.atlas_threshold_m);
  AtlasResult atlas;
  atlas.voxel_m = o.atlas_voxel_m;
  atlas.threshold_m = o.atlas_threshold_m;
  atlas.accuracy = SummarizeDistances(a.distances, {}).mean;
  atlas.completeness = SummarizeDistances(c.distances, {}).mean;
  atlas.precision = pr.precision;
  atlas.recall = pr.recall;
  atlas.fscore = pr.fscore;
  atlas.rec_points = rec_pts.vertices.size();
  atlas.gt_points = gt_pts.vertices.size();
  return atlas;
}

// Labels transferred from the reconstruction to each GT sample within label_max_dist_m
// (kNoPrediction otherwise), scored into *sem; returns the transferred labels.
std::vector<int32_t> ScoreSemantics(const Mesh& rec, bool rec_is_mesh, const PointCloud& rec_samples,
                                    const PointCloud& gt_samples, const DistanceQuery& comp,
                                    const ReconstructionEvalOptions& o, SemanticResult* sem) {
  std::vector<int32_t> predicted(gt_samples.vertices.size(), kNoPrediction);
  for (size_t i = 0; i < predicted.size(); ++i) {
    if (!(comp.distances[i] <= o.label_max_dist_m)) continue;
    predicted[i] = RecLabelAt(rec, rec_is_mesh, rec_samples, comp.nearest[i],
                              rec_is_mesh ? comp.closest[i] : Eigen::Vector3f::Zero());
  }
  sem->label_max_dist_m = o.label_max_dist_m;
  sem->metrics = ComputeSemanticMetrics(gt_samples.labels, predicted, o.ignore_label, o.unpredicted_as_errors);
  int64_t correct = 0;
  for (size_t i = 0; i < predicted.size(); ++i)
    if (static_cast<int>(gt_samples.labels[i]) != o.ignore_label && predicted[i] == gt_samples.labels[i]) ++correct;
  sem->completeness_of_semantics =
      sem->metrics.evaluated > 0 ? static_cast<double>(correct) / static_cast<double>(sem->metrics.evaluated) : 0.0;
  return predicted;
}

// The metrics as metrics.json holds them (defined below, with MetricsToJson).
nlohmann::json MetricsJson(const ReconstructionEvalResult& r, const LabelSet& labels);

// Every vertex that was finite before a transform is finite after it (a Sim(3) scale or points
// near the float range can overflow to infinity, and infinite points would poison every metric).
Status CheckStillFinite(const std::vector<Eigen::Vector3f>& before, const std::vector<Eigen::Vector3f>& after,
                        const char* what, const char* transform) {
  for (size_t i = 0; i < before.size(); ++i) {
    if (!before[i].allFinite() || after[i].allFinite()) continue;
    const Eigen::Vector3f& p = before[i];
    return InvalidArgument(std::string(what) + ": vertex " + std::to_string(i) + " (" + internal::ShortText(p.x()) + ", " +
                           internal::ShortText(p.y()) + ", " + internal::ShortText(p.z()) + ") leaves the float range under " + transform);
  }
  return Status::Ok();
}

// No NaN or infinity reaches metrics.json (it would be written as null): distances beyond the
// float range, or sums of them, are an error.
Status CheckMetricsFinite(const ReconstructionEvalResult& r) {
  const auto bad = internal::FirstNonFinite(MetricsJson(r, LabelSet()));
  if (!bad) return Status::Ok();
  return InvalidArgument("metric " + bad->key + " is " + internal::NonFiniteName(bad->value) +
                         " (distances too large for float precision: check the inputs' units and the transform); "
                         "no report is written");
}

}  // namespace

Expected<ReconstructionEvalResult> EvaluateReconstruction(const Mesh& rec_in, const Mesh& gt_in,
                                                          const ReconstructionEvalOptions& o,
                                                          ReconstructionEvalSamples* samples_out) {
  Stopwatch watch;
  SEMSLAM_RETURN_IF_ERROR(o.Check());
  SEMSLAM_RETURN_IF_ERROR(rec_in.Validate().WithContext("reconstruction"));
  SEMSLAM_RETURN_IF_ERROR(gt_in.Validate().WithContext("ground truth"));
  if (rec_in.vertices.empty()) return FailedPrecondition("the reconstruction is empty (no vertices)");
  if (gt_in.vertices.empty()) return FailedPrecondition("the ground truth is empty (no vertices)");
  SEMSLAM_ASSIGN_OR_RETURN(const InputModes modes, ResolveModes(rec_in, gt_in, o));
  const bool rec_is_mesh = modes.rec_is_mesh, gt_is_mesh = modes.gt_is_mesh, semantic = modes.semantic;

  ReconstructionEvalResult res;
  res.rec_mode = rec_is_mesh ? "mesh" : "cloud";
  res.gt_mode = gt_is_mesh ? "mesh" : "cloud";

  // Reconstruction in the GT frame, with its labels mapped to the GT label set.
  Mesh rec = rec_in;
  TransformMesh(o.gt_from_rec, &rec);
  SEMSLAM_RETURN_IF_ERROR(CheckStillFinite(rec_in.vertices, rec.vertices, "the reconstruction", "gt_from_rec (--transform)"));
  Mesh gt = gt_in;
  SemanticResult sem;
  if (semantic) {
    MapLabels(o.rec_label_map, &rec, &sem.rec_unmapped_labels);
    MapLabels(o.gt_label_map, &gt, &sem.gt_unmapped_labels);
  }
  if (!Step(o, "sampling", 0, 4, watch)) return Cancelled();

  SEMSLAM_ASSIGN_OR_RETURN(PointCloud gt_samples, MakeSamples(gt, gt_is_mesh, o, o.sampling.seed, "the ground truth"));
  SEMSLAM_ASSIGN_OR_RETURN(PointCloud rec_samples,
                           MakeSamples(rec, rec_is_mesh, o, o.sampling.seed + 1, "the reconstruction"));
  if (gt_samples.vertices.empty()) return FailedPrecondition("the ground truth gave no samples (zero surface area?)");
  if (rec_samples.vertices.empty())
    return FailedPrecondition("the reconstruction gave no samples (zero surface area?)");

  // GT distance structure (with normals for ICP).
  SEMSLAM_ASSIGN_OR_RETURN(
      const std::unique_ptr<SurfaceDistance> gt_target,
      SurfaceDistance::Build(gt_is_mesh ? gt : gt_samples, gt_is_mesh ? SurfaceKind::kMesh : SurfaceKind::kCloud,
                             o.icp_enabled));
  res.gt_from_rec = o.gt_from_rec;
  if (o.icp_enabled) {
    if (!Step(o, "icp", 1, 4, watch)) return Cancelled();
    SEMSLAM_ASSIGN_OR_RETURN(IcpResult icp, RefinePointToPlane(rec_samples.vertices, *gt_target, o.icp));
    const Eigen::Matrix4d refine = icp.target_from_source.ToMatrix();
    const std::vector<Eigen::Vector3f> before = rec_samples.vertices;
    TransformMesh(refine, &rec);
    TransformMesh(refine, &rec_samples);
    SEMSLAM_RETURN_IF_ERROR(CheckStillFinite(before, rec_samples.vertices, "the reconstruction samples", "the ICP refinement"));
    res.gt_from_rec = refine * o.gt_from_rec;
    res.icp = icp;
  }
  SEMSLAM_RETURN_IF_ERROR(CropSamples(o, gt, &rec_samples, &gt_samples));
  res.rec_samples = rec_samples.vertices.size();
  res.gt_samples = gt_samples.vertices.size();

  if (!Step(o, "distances", 2, 4, watch)) return Cancelled();
  SEMSLAM_ASSIGN_OR_RETURN(
      const std::unique_ptr<SurfaceDistance> rec_target,
      SurfaceDistance::Build(rec_is_mesh ? rec : rec_samples, rec_is_mesh ? SurfaceKind::kMesh : SurfaceKind::kCloud));
  DistanceQuery acc = gt_target->Query(rec_samples.vertices);
  DistanceQuery comp = rec_target->Query(gt_samples.vertices, /*want_closest=*/semantic && rec_is_mesh);
  ScoreDistances(acc.distances, comp.distances, o, &res);

  if (!Step(o, "atlas", 3, 4, watch)) return Cancelled();
  SEMSLAM_ASSIGN_OR_RETURN(res.atlas, ScoreAtlas(rec_samples, gt_samples, o));

  std::vector<int32_t> predicted;
  if (semantic) {
    predicted = ScoreSemantics(rec, rec_is_mesh, rec_samples, gt_samples, comp, o, &sem);
    res.semantic = sem;
  }
  res.seconds = watch.ElapsedSeconds();
  SEMSLAM_RETURN_IF_ERROR(CheckMetricsFinite(res));
  Step(o, "done", 4, 4, watch);

  if (samples_out != nullptr) {
    samples_out->rec = std::move(rec_samples);
    samples_out->rec_to_gt = std::move(acc.distances);
    samples_out->gt = std::move(gt_samples);
    samples_out->gt_to_rec = std::move(comp.distances);
    samples_out->gt_predicted = std::move(predicted);
  }
  return res;
}

namespace {

std::string Key(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

nlohmann::json StatsJson(const DistanceStats& s) {
  nlohmann::json j;
  j["mean"] = s.mean;
  j["median"] = s.median;
  j["rmse"] = s.rmse;
  j["max"] = s.max;
  j["count"] = s.count;
  nlohmann::json f = nlohmann::json::object();
  for (size_t i = 0; i < s.thresholds_m.size(); ++i) f[Key(s.thresholds_m[i])] = s.fraction_within[i];
  j["fraction_within"] = f;
  return j;
}

std::string ClassName(const LabelSet& labels, uint16_t id) {
  const LabelInfo* info = labels.FindById(id);
  return info != nullptr ? info->name : "class_" + std::to_string(id);
}

nlohmann::json MetricsJson(const ReconstructionEvalResult& r, const LabelSet& labels) {
  nlohmann::json j;
  j["units"] = "metres";
  j["accuracy"] = StatsJson(r.accuracy);
  j["accuracy"]["source"] = "reconstruction samples -> GT surface";
  j["completeness"] = StatsJson(r.completeness);
  j["completeness"]["source"] = "GT samples -> reconstruction";
  j["tanks_and_temples"] = {{"tau", r.tanks_and_temples.threshold_m},
                            {"precision", r.tanks_and_temples.precision},
                            {"recall", r.tanks_and_temples.recall},
                            {"fscore", r.tanks_and_temples.fscore}};
  nlohmann::json eth = nlohmann::json::array();
  for (const auto& e : r.eth3d)
    eth.push_back(
        {{"tolerance", e.tolerance_m}, {"accuracy", e.accuracy}, {"completeness", e.completeness}, {"f1", e.f1}});
  j["eth3d"] = eth;
  j["dtu"] = {{"max_dist", r.dtu.max_dist_m},
              {"accuracy", r.dtu.accuracy},
              {"completeness", r.dtu.completeness},
              {"overall", r.dtu.overall}};
  j["scannet_atlas"] = {{"voxel", r.atlas.voxel_m},       {"threshold", r.atlas.threshold_m},
                        {"accuracy", r.atlas.accuracy},   {"completeness", r.atlas.completeness},
                        {"precision", r.atlas.precision}, {"recall", r.atlas.recall},
                        {"fscore", r.atlas.fscore},       {"rec_points", r.atlas.rec_points},
                        {"gt_points", r.atlas.gt_points}};
  if (r.semantic) {
    const SemanticResult& s = *r.semantic;
    const SemanticMetrics& m = s.metrics;
    nlohmann::json sj;
    sj["miou"] = m.miou;
    sj["overall_accuracy"] = m.overall_accuracy;
    sj["mean_class_accuracy"] = m.mean_class_accuracy;
    sj["completeness_of_semantics"] = s.completeness_of_semantics;
    sj["label_max_dist"] = s.label_max_dist_m;
    sj["evaluated_samples"] = m.evaluated;
    sj["unpredicted_samples"] = m.unpredicted;
    sj["rec_unmapped_labels"] = s.rec_unmapped_labels;
    sj["gt_unmapped_labels"] = s.gt_unmapped_labels;
    nlohmann::json pc = nlohmann::json::array();
    for (const auto& c : m.per_class)
      pc.push_back({{"id", c.id},
                    {"name", ClassName(labels, c.id)},
                    {"iou", c.iou},
                    {"accuracy", c.accuracy},
                    {"gt_count", c.gt_count},
                    {"pred_count", c.pred_count},
                    {"true_positive", c.true_positive}});
    sj["per_class"] = pc;
    sj["confusion"] = {{"rows_gt_cols_pred", m.classes}, {"last_column", "no prediction"}, {"counts", m.confusion}};
    j["semantic"] = sj;
  }
  nlohmann::json align;
  std::vector<std::vector<double>> mat(4, std::vector<double>(4));
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) mat[a][b] = r.gt_from_rec(a, b);
  align["gt_from_rec"] = mat;
  if (r.icp)
    align["icp"] = {{"iterations", r.icp->iterations},
                    {"converged", r.icp->converged},
                    {"inlier_fraction", r.icp->inlier_fraction},
                    {"rmse", r.icp->rmse_m}};
  j["alignment"] = align;
  j["samples"] = {{"rec", r.rec_samples}, {"gt", r.gt_samples}, {"rec_mode", r.rec_mode}, {"gt_mode", r.gt_mode}};
  j["seconds"] = r.seconds;
  return j;
}

}  // namespace

std::string MetricsToJson(const ReconstructionEvalResult& r, const LabelSet& labels) {
  return MetricsJson(r, labels).dump(2) + "\n";
}

std::array<uint8_t, 3> DistanceColor(double d, double max_d) {
  if (!(d <= max_d)) return {128, 0, 0};
  const double t = std::clamp(max_d > 0 ? d / max_d : 0.0, 0.0, 1.0);
  double r, g, b;
  if (t < 0.5) {
    r = 0;
    g = 2 * t;
    b = 1 - 2 * t;
  } else {
    r = 2 * t - 1;
    g = 2 - 2 * t;
    b = 0;
  }
  return {static_cast<uint8_t>(std::lround(255 * r)), static_cast<uint8_t>(std::lround(255 * g)),
          static_cast<uint8_t>(std::lround(255 * b))};
}

Status EvalCompletenessOptions::Check() const {
  if (rec_path.empty()) return InvalidArgument("--rec (reconstruction PLY) is required");
  if (gt_path.empty()) return InvalidArgument("--gt (ground-truth PLY) is required");
  if (out_dir.empty()) return InvalidArgument("--out (output folder) is required");
  for (const auto& f : table_formats)
    if (f != "md" && f != "csv" && f != "json" && f != "tex")
      return InvalidArgument("unknown table format \"" + f + "\" (expected md, csv, json or tex)");
  if (!(color_max_dist_m > 0)) return InvalidArgument("colour ramp distance must be > 0 m");
  if (!observed_voxels_path.empty() && !(observed_voxel_size_m > 0))
    return InvalidArgument("observed voxel size must be > 0 m");
  if (observed_dilation < 0 || observed_dilation > VoxelMask::kMaxDilation)
    return InvalidArgument("--observed_dilation must be in [0, " + std::to_string(VoxelMask::kMaxDilation) +
                           "] voxels, got " + std::to_string(observed_dilation));
  return eval.Check();
}

namespace {

Expected<Mesh> ReadInput(const std::filesystem::path& path, const char* what) {
  if (!std::filesystem::exists(path)) return NotFound(std::string(what) + " file " + path.string() + " does not exist");
  Expected<Mesh> mesh = io::ReadPly(path);
  if (!mesh.ok()) return Status(mesh.status().code(), std::string(what) + ": " + mesh.status().message());
  if (mesh->vertices.empty())
    return FailedPrecondition(std::string(what) + " " + path.string() + " is empty (0 vertices)");
  return mesh;
}

void AddRow(io::ResultTable* t, const std::string& metric, double value, const std::string& source) {
  (void)t->AddRow({metric, value, source});
}

io::ResultTable MakeTable(const ReconstructionEvalResult& r, const LabelSet& labels) {
  io::ResultTable t({"metric", "value", "source"});
  t.title = "eval_completeness";
  t.set_precision(4);
  const auto stats = [&](const std::string& name, const DistanceStats& s) {
    AddRow(&t, name + ".mean [m]", s.mean, "semslam");
    AddRow(&t, name + ".median [m]", s.median, "semslam");
    AddRow(&t, name + ".rmse [m]", s.rmse, "semslam");
    for (size_t i = 0; i < s.thresholds_m.size(); ++i)
      AddRow(&t, name + ".within_" + Key(s.thresholds_m[i]) + "m", s.fraction_within[i], "semslam");
  };
  stats("accuracy", r.accuracy);
  stats("completeness", r.completeness);
  const std::string tau = Key(r.tanks_and_temples.threshold_m);
  AddRow(&t, "precision@" + tau + "m", r.tanks_and_temples.precision, "Tanks and Temples");
  AddRow(&t, "recall@" + tau + "m", r.tanks_and_temples.recall, "Tanks and Temples");
  AddRow(&t, "fscore@" + tau + "m", r.tanks_and_temples.fscore, "Tanks and Temples");
  for (const auto& e : r.eth3d) {
    const std::string k = Key(e.tolerance_m);
    AddRow(&t, "accuracy@" + k + "m", e.accuracy, "ETH3D");
    AddRow(&t, "completeness@" + k + "m", e.completeness, "ETH3D");
    AddRow(&t, "f1@" + k + "m", e.f1, "ETH3D");
  }
  const std::string cap = " (cap " + Key(r.dtu.max_dist_m) + " m)";
  AddRow(&t, "accuracy.mean [m]" + cap, r.dtu.accuracy, "DTU");
  AddRow(&t, "completeness.mean [m]" + cap, r.dtu.completeness, "DTU");
  AddRow(&t, "overall [m]" + cap, r.dtu.overall, "DTU");
  AddRow(&t, "accuracy [m]", r.atlas.accuracy, "ScanNet/Atlas");
  AddRow(&t, "completeness [m]", r.atlas.completeness, "ScanNet/Atlas");
  const std::string at = "@" + Key(r.atlas.threshold_m) + "m";
  AddRow(&t, "precision" + at, r.atlas.precision, "ScanNet/Atlas");
  AddRow(&t, "recall" + at, r.atlas.recall, "ScanNet/Atlas");
  AddRow(&t, "fscore" + at, r.atlas.fscore, "ScanNet/Atlas");
  if (r.semantic) {
    const auto& s = *r.semantic;
    AddRow(&t, "mIoU", s.metrics.miou, "semantic");
    AddRow(&t, "overall accuracy", s.metrics.overall_accuracy, "semantic");
    AddRow(&t, "mean class accuracy", s.metrics.mean_class_accuracy, "semantic");
    AddRow(&t, "completeness of semantics@" + Key(s.label_max_dist_m) + "m", s.completeness_of_semantics, "semantic");
    for (const auto& c : s.metrics.per_class)
      if (c.gt_count > 0) AddRow(&t, "IoU " + ClassName(labels, c.id), c.iou, "semantic");
  }
  return t;
}


// A --rec_label_map / --gt_label_map (EvalCompletenessOptions): the YAML map by class name resolved
// from the labels.csv beside `ply` into `target`, or the deprecated CSV of ids (one warning).
Expected<LabelMapping> LoadLabelMapping(const std::filesystem::path& map_path, const std::filesystem::path& ply,
                                        const LabelSet& target, const std::string& flag,
                                        std::vector<std::string>* warnings) {
  if (!io::IsYamlLabelMap(map_path)) {
    SEMSLAM_ASSIGN_OR_RETURN(LabelMapping csv, ReadLabelMapping(map_path));
    warnings->push_back(map_path.string() + ": " + flag +
                        " as a CSV of ids is deprecated; use a YAML map by class name (configs/label_maps/*.yaml, "
                        "docs/labels.md)");
    SEMSLAM_LOG_WARN("{}", warnings->back());
    return csv;
  }
  SEMSLAM_ASSIGN_OR_RETURN(const io::LabelMapFile file, io::ReadLabelMap(map_path));
  const std::filesystem::path names_path = ply.parent_path() / "labels.csv";
  if (!std::filesystem::exists(names_path))
    return FailedPrecondition(map_path.string() + " (" + flag + ") maps classes by name, but " + ply.string() +
                              " has no labels.csv beside it to name its label ids (fuse_tsdf and dataset synth "
                              "write one)");
  SEMSLAM_ASSIGN_OR_RETURN(const LabelSet source, LabelSet::ReadCsv(names_path));
  SEMSLAM_ASSIGN_OR_RETURN(const auto resolved,
                           io::ResolveLabelMap(file, io::NamesById(source), target, "the evaluation's label set (--labels)"));
  LabelMapping mapping;
  for (size_t id = 0; id < resolved.size(); ++id)
    if (resolved[id]) mapping.table[static_cast<uint16_t>(id)] = *resolved[id];
  return mapping;
}

// Removes the GT vertices (and the faces touching them) or faces labelled with a skipped class.
SkippedClasses RemoveClasses(const std::vector<uint16_t>& ids, Mesh* gt) {
  SkippedClasses s;
  s.gt_vertices = gt->num_vertices();
  s.gt_faces = gt->num_faces();
  auto skipped = [&](uint16_t l) { return std::find(ids.begin(), ids.end(), l) != ids.end(); };
  std::vector<bool> drop_vertex(gt->num_vertices(), false);
  if (gt->has_labels())
    for (size_t i = 0; i < gt->num_vertices(); ++i) drop_vertex[i] = skipped(gt->labels[i]);
  Mesh out;
  std::vector<int64_t> new_index(gt->num_vertices(), -1);
  for (size_t i = 0; i < gt->num_vertices(); ++i) {
    if (drop_vertex[i]) continue;
    new_index[i] = static_cast<int64_t>(out.vertices.size());
    out.vertices.push_back(gt->vertices[i]);
    if (gt->has_normals()) out.normals.push_back(gt->normals[i]);
    if (gt->has_colors()) out.colors.push_back(gt->colors[i]);
    if (gt->has_labels()) out.labels.push_back(gt->labels[i]);
    if (gt->has_instances()) out.instances.push_back(gt->instances[i]);
    if (gt->has_confidences()) out.confidences.push_back(gt->confidences[i]);
  }
  for (size_t f = 0; f < gt->num_faces(); ++f) {
    const auto& face = gt->faces[f];
    if (gt->has_face_labels() && skipped(gt->face_labels[f])) continue;
    if (new_index[face[0]] < 0 || new_index[face[1]] < 0 || new_index[face[2]] < 0) continue;
    out.faces.push_back({static_cast<uint32_t>(new_index[face[0]]), static_cast<uint32_t>(new_index[face[1]]),
                         static_cast<uint32_t>(new_index[face[2]])});
    if (gt->has_face_labels()) out.face_labels.push_back(gt->face_labels[f]);
  }
  s.gt_vertices_removed = s.gt_vertices - out.num_vertices();
  s.gt_faces_removed = s.gt_faces - out.num_faces();
  *gt = std::move(out);
  return s;
}

// --skip_classes on a labelled GT (nothing to do on an unlabelled one): removes them, one info line.
Expected<std::optional<SkippedClasses>> SkipGtClasses(const std::vector<std::string>& names, const LabelSet& labels,
                                                      Mesh* gt) {
  const bool any = std::any_of(names.begin(), names.end(), [](const std::string& n) { return !n.empty(); });
  if (!any || (!gt->has_labels() && !gt->has_face_labels())) return std::optional<SkippedClasses>();
  std::vector<uint16_t> ids;
  std::vector<std::string> resolved;
  for (const std::string& n : names) {
    if (n.empty()) continue;
    int64_t id = 0;
    if (const LabelInfo* info = labels.FindByName(n)) {
      ids.push_back(info->id);
      resolved.push_back(info->name);
    } else if (ParseInt64(n, &id) && id >= 0 && id <= 65535) {
      ids.push_back(static_cast<uint16_t>(id));
      const LabelInfo* by_id = labels.FindById(static_cast<uint16_t>(id));
      resolved.push_back(by_id != nullptr ? by_id->name : n);
    } else {
      return InvalidArgument("--skip_classes: '" + n + "' is no class name or id of the label set (--labels)");
    }
  }
  SkippedClasses s = RemoveClasses(ids, gt);
  s.classes = resolved;
  std::string list;
  for (const std::string& c : s.classes) list += (list.empty() ? "" : ", ") + c;
  SEMSLAM_LOG_INFO("eval_completeness: --skip_classes {}: removed {} of {} GT vertices and {} of {} GT faces "
                   "before scoring (--skip_classes '' keeps them)",
                   list, s.gt_vertices_removed, s.gt_vertices, s.gt_faces_removed, s.gt_faces);
  return std::optional<SkippedClasses>(s);
}

nlohmann::json SkippedJson(const SkippedClasses& s) {
  return {{"classes", s.classes},
          {"gt_vertices", s.gt_vertices},
          {"gt_vertices_removed", s.gt_vertices_removed},
          {"gt_faces", s.gt_faces},
          {"gt_faces_removed", s.gt_faces_removed}};
}

// The label set, the label maps and --skip_classes (on *gt) of one run.
Status PrepareLabels(const EvalCompletenessOptions& options, ReconstructionEvalOptions* eval, LabelSet* labels, Mesh* gt,
                     EvalCompletenessSummary* summary) {
  *labels = IndoorLabelSet();
  if (!options.label_set_path.empty()) {
    SEMSLAM_ASSIGN_OR_RETURN(*labels, LabelSet::ReadCsv(options.label_set_path));
  }
  if (!options.rec_label_map_path.empty()) {
    SEMSLAM_ASSIGN_OR_RETURN(eval->rec_label_map, LoadLabelMapping(options.rec_label_map_path, options.rec_path,
                                                                   *labels, "--rec_label_map", &summary->warnings));
  }
  if (!options.gt_label_map_path.empty()) {
    SEMSLAM_ASSIGN_OR_RETURN(eval->gt_label_map, LoadLabelMapping(options.gt_label_map_path, options.gt_path, *labels,
                                                                  "--gt_label_map", &summary->warnings));
  }
  SEMSLAM_ASSIGN_OR_RETURN(summary->skipped, SkipGtClasses(options.skip_classes, *labels, gt));
  return Status::Ok();
}

}  // namespace

Expected<EvalCompletenessSummary> RunEvalCompleteness(const EvalCompletenessOptions& options) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  EvalCompletenessSummary summary;
  Stopwatch watch;
  ReconstructionEvalOptions eval = options.eval;
  SEMSLAM_ASSIGN_OR_RETURN(const Mesh rec, ReadInput(options.rec_path, "reconstruction"));
  SEMSLAM_ASSIGN_OR_RETURN(Mesh gt, ReadInput(options.gt_path, "ground truth"));
  if (!options.transform_path.empty()) {
    SEMSLAM_ASSIGN_OR_RETURN(eval.gt_from_rec, ReadTransformFile(options.transform_path));
  }
  LabelSet labels;
  SEMSLAM_RETURN_IF_ERROR(PrepareLabels(options, &eval, &labels, &gt, &summary));
  if (!options.observed_voxels_path.empty()) {
    SEMSLAM_ASSIGN_OR_RETURN(const Mesh observed, ReadInput(options.observed_voxels_path, "observed voxels"));
    // Adds to a mask the caller built (e.g. from depth frames), else starts one.
    if (!eval.observed_mask) eval.observed_mask = VoxelMask(options.observed_voxel_size_m);
    SEMSLAM_RETURN_IF_ERROR(eval.observed_mask->AddPoints(observed.vertices, options.observed_dilation)
                                .WithContext(options.observed_voxels_path.string() + " (--observed_voxel_size_m)"));
  }
  summary.read_seconds = watch.ElapsedSeconds();

  watch.Restart();
  ReconstructionEvalSamples samples;
  auto result = EvaluateReconstruction(rec, gt, eval, options.write_colored ? &samples : nullptr);
  if (!result.ok() && result.status().code() != StatusCode::kCancelled)
    return result.status().WithContext(options.rec_path.string() + " vs " + options.gt_path.string());
  SEMSLAM_ASSIGN_OR_RETURN(summary.result, std::move(result));
  summary.eval_seconds = watch.ElapsedSeconds();

  watch.Restart();
  SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(options.out_dir));
  nlohmann::json metrics = MetricsJson(summary.result, labels);
  if (summary.skipped) metrics["skipped_classes"] = SkippedJson(*summary.skipped);
  summary.metrics_json = metrics.dump(2) + "\n";
  const auto metrics_path = options.out_dir / "metrics.json";
  SEMSLAM_RETURN_IF_ERROR(AtomicWriteString(metrics_path, summary.metrics_json));
  summary.written.push_back(metrics_path);
  const io::ResultTable table = MakeTable(summary.result, labels);
  for (const auto& f : options.table_formats) {
    const std::string name = f == "json" ? "metrics_table.json" : "metrics." + f;
    SEMSLAM_RETURN_IF_ERROR(table.Write(options.out_dir / name));
    summary.written.push_back(options.out_dir / name);
  }
  if (options.write_colored) {
    const double max_d = options.color_max_dist_m;
    PointCloud rec_vis;
    rec_vis.vertices = samples.rec.vertices;
    for (float d : samples.rec_to_gt) rec_vis.colors.push_back(DistanceColor(d, max_d));
    rec_vis.confidences.reserve(samples.rec_to_gt.size());
    for (float d : samples.rec_to_gt) rec_vis.confidences.push_back(d);  // distance in metres, for inspection
    SEMSLAM_RETURN_IF_ERROR(io::WritePly(options.out_dir / "rec_accuracy.ply", rec_vis));
    summary.written.push_back(options.out_dir / "rec_accuracy.ply");

    PointCloud gt_vis;
    gt_vis.vertices = samples.gt.vertices;
    const double covered = eval.tnt_tau_m;
    for (float d : samples.gt_to_rec)
      gt_vis.colors.push_back(d <= covered ? std::array<uint8_t, 3>{40, 200, 40} : std::array<uint8_t, 3>{220, 30, 30});
    gt_vis.confidences.assign(samples.gt_to_rec.begin(), samples.gt_to_rec.end());
    SEMSLAM_RETURN_IF_ERROR(io::WritePly(options.out_dir / "gt_completeness.ply", gt_vis));
    summary.written.push_back(options.out_dir / "gt_completeness.ply");

    if (summary.result.semantic) {
      PointCloud sem_vis;
      sem_vis.vertices = samples.gt.vertices;
      sem_vis.labels = samples.gt.labels;
      for (size_t i = 0; i < samples.gt.vertices.size(); ++i) {
        const uint16_t g = samples.gt.labels[i];
        const int32_t p = samples.gt_predicted[i];
        if (static_cast<int>(g) == eval.ignore_label) {
          sem_vis.colors.push_back({200, 200, 200});  // ignored: light grey
        } else if (p == kNoPrediction) {
          sem_vis.colors.push_back({60, 60, 60});  // not reconstructed: dark grey
        } else if (p == g) {
          sem_vis.colors.push_back(labels.Color(g));  // correct: class colour
        } else {
          sem_vis.colors.push_back({255, 0, 0});  // wrong label: red
        }
      }
      SEMSLAM_RETURN_IF_ERROR(io::WritePly(options.out_dir / "semantic_errors.ply", sem_vis));
      summary.written.push_back(options.out_dir / "semantic_errors.ply");
    }
  }
  summary.write_seconds = watch.ElapsedSeconds();
  return summary;
}

}  // namespace semslam::eval
