#include "semslam/mvs/mvs_depth.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <optional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "semslam/core/file_util.h"
#include "semslam/core/logging.h"
#include "semslam/core/trajectory.h"
#include "semslam/datasets/dataset_ops.h"
#include "semslam/datasets/frame_selection.h"
#include "semslam/datasets/frame_source.h"
#include "semslam/eval/depth_metrics.h"
#include "semslam/io/image_io.h"
#include "semslam/io/ply.h"
#include "semslam/io/trajectory_io.h"
#include "semslam/mvs/colmap_workspace.h"

namespace semslam::mvs {
namespace {

namespace fs = std::filesystem;

struct MvsPosedFrame {
  size_t index = 0;
  std::string name;
  Rigid3d pose;
  std::string image_name;  // COLMAP workspace: the model's image name
  fs::path image;          // COLMAP workspace: the image file
};

// Every frame of the input (not only the selected ones), for matching geo fixes by name.
struct MvsGeoCandidate {
  std::string name;             // frame name
  std::string image_name;       // COLMAP workspace: the model's image name
  std::optional<Rigid3d> pose;  // world_from_cam, where the frame has one
};

struct MvsKeyResult {
  size_t posed = 0;  // into the posed-frame list
  DepthImage depth;  // after the cost limit, then after consistency
  DepthImage photometric;  // after the cost limit
  Image<float> normal;
  ColorImage color;
  std::vector<size_t> sources;  // posed-frame positions of the source views
  DepthDomain domain;
  PatchMatchResult pm;          // the photometric planes (kept for the geometric pass only)
};

struct MvsCachedImage {
  MvsImage image;
  ColorImage color;  // RGB
};

struct MvsRun {
  const MvsDepthOptions& o;
  std::unique_ptr<datasets::FrameSource> source;  // null for a COLMAP workspace
  Camera camera;
  std::vector<Eigen::Vector3d> sparse;            // COLMAP points3D
  std::vector<MvsPosedFrame> frames;
  std::vector<Rigid3d> poses;
  std::vector<MvsGeoCandidate> geo_candidates;  // with o.geo only
  std::map<size_t, MvsCachedImage> cache;  // by posed-frame position
  TimingStats timing;
  MvsDepthSummary summary;
  ColmapWorkspace workspace;  // a COLMAP input: its camera's undistortion (images are read through it)
};

Expected<Trajectory> MvsLoadPoses(const MvsDepthOptions& o, const datasets::FrameSource& source, std::string* name) {
  Trajectory traj;
  if (!o.trajectory.empty()) {
    SEMSLAM_ASSIGN_OR_RETURN(traj, io::ReadTrajectory(o.trajectory));
    *name = o.trajectory.string();
  } else {
    if (!source.ground_truth() || source.ground_truth()->empty())
      return InvalidArgument(fmt::format("{}: the dataset has no ground-truth poses; pass --trajectory FILE",
                                         o.dataset.string()));
    traj = *source.ground_truth();
    *name = o.dataset.string() + " (ground truth)";
  }
  if (traj.empty()) return InvalidArgument(fmt::format("{}: trajectory has no poses", *name));
  return traj;
}

// Frames of a COLMAP workspace: its images in natural name order (NaturalLess), then first_frame / stride / max_frames.
Status MvsOpenWorkspace(MvsRun* run) {
  const MvsDepthOptions& o = run->o;
  SEMSLAM_ASSIGN_OR_RETURN(run->workspace, ReadColmapWorkspace(o.workspace));
  const ColmapWorkspace& ws = run->workspace;
  run->summary.layout = "colmap workspace (" + ws.model_dir.string() + ")";
  if (ws.undistortion.active()) run->summary.layout += ", " + ws.undistortion.model + " camera undistorted to PINHOLE";
  run->summary.dataset_frames = ws.images.size();
  run->summary.sparse_points = ws.points.size();
  run->camera = ws.camera;
  run->sparse = ws.points;
  SEMSLAM_ASSIGN_OR_RETURN(const std::vector<size_t> indices,
                           datasets::SelectFrameIndices({o.first_frame, o.stride, o.max_frames}, ws.images.size(),
                                                        o.workspace.string()));
  if (!o.geo.empty())
    for (const ColmapWorkspaceImage& im : ws.images)
      run->geo_candidates.push_back({ColmapFrameName(im.name), im.name, im.world_from_cam});
  for (size_t i : indices) {
    const ColmapWorkspaceImage& im = ws.images[i];
    run->frames.push_back({i, ColmapFrameName(im.name), im.world_from_cam, im.name, im.path});
    run->poses.push_back(im.world_from_cam);
  }
  run->summary.frames_posed = run->frames.size();
  if (run->frames.size() < 2)
    return InvalidArgument(fmt::format("{}: {} images selected; mvs_depth needs at least 2", ws.model_dir.string(),
                                       run->frames.size()));
  return Status::Ok();
}

Status MvsOpen(MvsRun* run) {
  const MvsDepthOptions& o = run->o;
  if (!o.workspace.empty()) return MvsOpenWorkspace(run);
  datasets::OpenOptions open;
  open.layout = o.layout;
  open.skip_bad_frames = o.skip_bad_frames;
  SEMSLAM_ASSIGN_OR_RETURN(run->source, datasets::OpenDataset(o.dataset, open));
  const datasets::FrameSource& src = *run->source;
  run->summary.skipped_frames = src.skipped_frames();
  run->summary.layout = src.layout();
  run->summary.dataset_frames = src.size();
  run->camera = src.camera();
  if (src.size() == 0) return InvalidArgument(fmt::format("{}: the dataset has no frames", o.dataset.string()));
  if (src.camera().HasDistortion())
    return InvalidArgument(fmt::format("{}: the camera has {} distortion; mvs_depth needs undistorted (pinhole) images",
                                       o.dataset.string(), CameraModelName(src.camera().model)));
  std::string pose_name;
  SEMSLAM_ASSIGN_OR_RETURN(const Trajectory traj, MvsLoadPoses(o, src, &pose_name));
  SEMSLAM_ASSIGN_OR_RETURN(const std::vector<size_t> indices,
                           datasets::SelectFrameIndices({o.first_frame, o.stride, o.max_frames}, src.size(),
                                                        o.dataset.string()));
  const auto tol = static_cast<int64_t>(o.max_time_diff_s * 1e9);
  if (!o.geo.empty())
    for (size_t i = 0; i < src.size(); ++i)
      run->geo_candidates.push_back(
          {src.frame_name(i), {}, traj.PoseAt(src.stamp(i), PoseLookup::Interpolated(tol, tol))});
  for (size_t i : indices) {
    const auto pose = traj.PoseAt(src.stamp(i), PoseLookup::Interpolated(tol, tol));
    if (!pose) continue;
    run->frames.push_back({i, src.frame_name(i), *pose});
    run->poses.push_back(*pose);
  }
  run->summary.frames_posed = run->frames.size();
  if (run->frames.size() < 2)
    return InvalidArgument(fmt::format("{}: {} of the {} selected frames have a pose; mvs_depth needs at least 2",
                                       pose_name, run->frames.size(), indices.size()));
  if (run->frames.size() < indices.size())
    run->summary.warnings.push_back(fmt::format("{}: {} of {} selected frames have no pose and were skipped",
                                                pose_name, indices.size() - run->frames.size(), indices.size()));
  return Status::Ok();
}

// The fix of each named frame (by frame name, image name, or the fix name without its extension).
Expected<std::vector<std::pair<const GeoFix*, size_t>>> MvsMatchGeoFixes(const MvsRun& run,
                                                                         const std::vector<GeoFix>& fixes) {
  const MvsDepthOptions& o = run.o;
  std::map<std::string, size_t> by_name;
  for (size_t i = 0; i < run.geo_candidates.size(); ++i) {
    by_name.emplace(run.geo_candidates[i].name, i);
    if (!run.geo_candidates[i].image_name.empty()) by_name.emplace(run.geo_candidates[i].image_name, i);
  }
  const std::string input = o.workspace.empty() ? o.dataset.string() : o.workspace.string();
  std::vector<std::pair<const GeoFix*, size_t>> matched;
  for (const GeoFix& f : fixes) {
    auto it = by_name.find(f.name);
    if (it == by_name.end()) it = by_name.find(fs::path(f.name).replace_extension().string());
    if (it == by_name.end())
      return InvalidArgument(fmt::format("{}:{}: '{}' names no frame or image of {} (its frames are named like '{}')",
                                         o.geo.string(), f.line, f.name, input,
                                         run.geo_candidates.empty() ? "" : run.geo_candidates.front().name));
    matched.emplace_back(&f, it->second);
  }
  return matched;
}

// With o.geo: the Sim(3) enu_from_world from the posed frames' camera centres to their fixes in
// local ENU, applied to every pose and sparse point before view selection (so depth is metric).
Status MvsGeoReference(MvsRun* run) {
  const MvsDepthOptions& o = run->o;
  if (o.geo.empty()) return Status::Ok();
  SEMSLAM_ASSIGN_OR_RETURN(const std::vector<GeoFix> fixes, ReadGeoFixes(o.geo));
  MvsGeoSummary& g = run->summary.geo;
  g.fixes_file = o.geo.string();
  g.fixes_read = fixes.size();
  if (!o.geo_origin.empty()) {
    SEMSLAM_ASSIGN_OR_RETURN(g.origin, ParseGeoPoint(o.geo_origin, "--geo_origin"));
    g.origin_source = "geo_origin";
  } else {
    g.origin = fixes.front().position;
    g.origin_source = fmt::format("first fix '{}' ({}:{})", fixes.front().name, o.geo.string(), fixes.front().line);
  }
  SEMSLAM_ASSIGN_OR_RETURN(const auto matched, MvsMatchGeoFixes(*run, fixes));
  std::vector<Eigen::Vector3d> world, enu;
  std::vector<std::string> names;
  for (const auto& [fix, c] : matched) {
    if (!run->geo_candidates[c].pose) continue;  // a frame without a pose has no camera centre
    world.push_back(run->geo_candidates[c].pose->translation);
    enu.push_back(GeodeticToEnu(g.origin, fix->position));
    names.push_back(fix->name);
  }
  if (world.size() < matched.size())
    run->summary.warnings.push_back(fmt::format("{}: {} of {} fixes name frames without a pose (not used)",
                                                o.geo.string(), matched.size() - world.size(), matched.size()));
  SEMSLAM_ASSIGN_OR_RETURN(g.alignment, AlignToEnu(world, enu, o.geo_align, o.geo.string()));
  for (size_t i = 0; i < names.size(); ++i)
    if (!g.alignment.inlier[i]) g.outlier_names.push_back(names[i]);
  if (!g.outlier_names.empty())
    run->summary.warnings.push_back(
        fmt::format("{}: {} fix(es) disagree with the Sim(3) by more than {} m and were "
                    "left out (run.json results.geo.outliers)",
                    o.geo.string(), g.outlier_names.size(), o.geo_align.inlier_threshold_m));
  g.georeferenced = true;
  const Sim3d& s = g.alignment.enu_from_world;
  SEMSLAM_LOG_INFO(
      "mvs_depth: geo: Sim(3) to local ENU at {:.8f}, {:.8f}, {:.3f} m: scale {:.6g}, RMS residual {:.3g} m "
      "over {} of {} fixes",
      g.origin.lat_deg, g.origin.lon_deg, g.origin.alt_m, s.scale, g.alignment.rms_m, g.alignment.inliers,
      g.alignment.fixes);
  for (MvsPosedFrame& f : run->frames) f.pose = s.TransformPose(f.pose);
  for (Rigid3d& p : run->poses) p = s.TransformPose(p);
  for (Eigen::Vector3d& p : run->sparse) p = s * p;
  run->geo_candidates.clear();
  return Status::Ok();
}

nlohmann::json MvsGeoPoseJson(const Eigen::Quaterniond& q, const Eigen::Vector3d& t) {
  return {{"rotation_xyzw", {q.x(), q.y(), q.z(), q.w()}}, {"translation", {t.x(), t.y(), t.z()}}};
}

// geo.json beside fused.ply: the WGS84 origin of the output frame (local ENU) and the Sim(3) from
// the input's frame to it. The same fields as run.json's results.geo.
Status MvsWriteGeoJson(MvsRun* run) {
  const MvsGeoSummary& g = run->summary.geo;
  if (!g.georeferenced) return Status::Ok();
  const Sim3d& s = g.alignment.enu_from_world;
  const Rigid3d ecef = EcefFromEnu(g.origin);
  nlohmann::json j = MvsGeoPoseJson(s.rotation, s.translation);
  j["scale"] = s.scale;
  const nlohmann::json doc = {
      {"datum", "WGS84"},
      {"world_frame", "ENU (x east, y north, z up) at the origin"},
      {"origin", {{"lat_deg", g.origin.lat_deg}, {"lon_deg", g.origin.lon_deg}, {"alt_m", g.origin.alt_m}}},
      {"origin_source", g.origin_source},
      {"ecef_from_enu", MvsGeoPoseJson(ecef.rotation, ecef.translation)},
      {"enu_from_input", j},
      {"residual",
       {{"rms_m", g.alignment.rms_m},
        {"max_m", g.alignment.max_residual_m},
        {"fixes", g.alignment.fixes},
        {"inliers", g.alignment.inliers},
        {"outliers", g.outlier_names}}},
      {"fixes_file", g.fixes_file}};
  const fs::path path = run->o.out_dir / "geo.json";
  SEMSLAM_RETURN_IF_ERROR(AtomicWriteString(path, doc.dump(2) + "\n"));
  run->summary.outputs.push_back(path);
  return Status::Ok();
}

// RGB of a 1- or 3-channel 8-bit image.
ColorImage MvsRgb(const ColorImage& image) {
  if (image.channels() == 3) return image;
  ColorImage rgb(image.width(), image.height(), 3);
  for (size_t i = 0; i < image.num_pixels(); ++i)
    for (int c = 0; c < 3; ++c) rgb.data()[i * 3 + c] = image.data()[i * image.channels()];
  return rgb;
}

Expected<const MvsCachedImage*> MvsImageAt(MvsRun* run, size_t posed) {
  if (auto it = run->cache.find(posed); it != run->cache.end()) return &it->second;
  ScopedTimer t(&run->timing, "read");
  MvsCachedImage im;
  if (run->source) {
    datasets::ReadOptions ro;
    ro.depth = false;
    ro.imu = false;
    SEMSLAM_ASSIGN_OR_RETURN(RgbdFrame f, run->source->Read(run->frames[posed].index, ro));
    im.color = MvsRgb(f.color.empty() ? f.gray : f.color);
  } else {
    SEMSLAM_ASSIGN_OR_RETURN(ColorImage c, ReadColmapWorkspaceImage(run->workspace, run->frames[posed].image));
    if (c.width() != run->camera.width || c.height() != run->camera.height)
      return InvalidArgument(fmt::format("{}: the image is {}x{}, its camera {}x{}", run->frames[posed].image.string(),
                                         c.width(), c.height(), run->camera.width, run->camera.height));
    im.color = MvsRgb(c);
  }
  im.image.gray = GrayFloat(im.color);
  im.image.camera = run->camera;
  im.image.world_from_cam = run->frames[posed].pose;
  return &run->cache.emplace(posed, std::move(im)).first->second;
}

// The sparse points in front of the camera at `pose` and inside its image.
std::vector<Eigen::Vector3d> MvsVisibleSparse(const MvsRun& run, const Rigid3d& pose) {
  std::vector<Eigen::Vector3d> seen;
  const Rigid3d cam_from_world = pose.Inverse();
  for (const Eigen::Vector3d& p : run.sparse) {
    const auto uv = run.camera.Project(cam_from_world * p);
    if (uv && uv->x() >= -0.5 && uv->y() >= -0.5 && uv->x() < run.camera.width - 0.5 &&
        uv->y() < run.camera.height - 0.5)
      seen.push_back(p);
  }
  return seen;
}

double MvsMedianDepth(const DepthImage& d) {
  std::vector<float> v;
  for (size_t i = 0; i < d.num_pixels(); ++i)
    if (d.data()[i] > 0) v.push_back(d.data()[i]);
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// The search domain for a keyframe: a plane through the previous keyframe's points, else global.
// The plane comes from the sparse points seen by the keyframe when there is no previous keyframe.
DepthDomain MvsDomain(const MvsRun& run, const Camera& camera, const Rigid3d& pose,
                      const std::vector<Eigen::Vector3d>& prev_points, const std::vector<Eigen::Vector3d>& seen_sparse,
                      std::string* kind) {
  const MvsDepthOptions& o = run.o;
  *kind = "global";
  const bool from_sparse = prev_points.empty();
  const std::vector<Eigen::Vector3d>& points = from_sparse ? seen_sparse : prev_points;
  if (o.dynamic_domain && points.size() >= 3) {
    if (auto plane = FitPlaneRansac(points, o.plane); plane.ok()) {
      *kind = from_sparse ? "sparse_plane" : "plane";
      return DomainFromPlane(camera, pose, *plane, o.min_depth_m, o.max_depth_m, o.domain);
    }
  }
  return GlobalDomain(camera.width, camera.height, o.min_depth_m, o.max_depth_m);
}

// One keyframe: view selection, domain, PatchMatch, cost limit.
Expected<MvsKeyResult> MvsKeyframe(MvsRun* run, size_t posed, const std::vector<Eigen::Vector3d>& prev_points,
                                   double scene_depth, MvsKeyframeSummary* ks) {
  const MvsDepthOptions& o = run->o;
  const Camera& camera = run->camera;
  const std::vector<Eigen::Vector3d> seen_sparse = MvsVisibleSparse(*run, run->poses[posed]);
  const std::vector<Eigen::Vector3d> scene = ReferenceScenePoints(
      camera, run->poses[posed], seen_sparse.size() >= 5 ? seen_sparse : prev_points, scene_depth);
  const std::vector<ViewCandidate> views = SelectSourceViews(posed, run->poses, camera, scene, o.views);
  ks->frame = run->frames[posed].name;
  ks->index = run->frames[posed].index;
  ks->scene_depth_m = scene_depth;
  MvsKeyResult r;
  r.posed = posed;
  if (views.empty()) {
    run->summary.warnings.push_back(fmt::format("frame {}: no source view passes the view selection; no depth",
                                                ks->frame));
    r.depth = DepthImage(camera.width, camera.height, 1, 0.0f);
    r.normal = Image<float>(camera.width, camera.height, 3, 0.0f);
    r.photometric = r.depth;
    SEMSLAM_ASSIGN_OR_RETURN(const MvsCachedImage* ref, MvsImageAt(run, posed));
    r.color = ref->color;
    return r;
  }
  SEMSLAM_ASSIGN_OR_RETURN(const MvsCachedImage* ref, MvsImageAt(run, posed));
  r.color = ref->color;
  std::vector<MvsImage> sources;
  for (const ViewCandidate& v : views) {
    SEMSLAM_ASSIGN_OR_RETURN(const MvsCachedImage* s, MvsImageAt(run, v.index));
    sources.push_back(s->image);
    ks->sources.push_back(run->frames[v.index].name);
    ks->source_baseline_ratios.push_back(v.baseline_ratio);
  }
  for (const ViewCandidate& v : views) r.sources.push_back(v.index);
  r.domain = MvsDomain(*run, camera, run->poses[posed], prev_points, seen_sparse, &ks->domain);
  Stopwatch watch;
  SEMSLAM_ASSIGN_OR_RETURN(PatchMatchResult pm, RunPatchMatch(ref->image, sources, r.domain, o.patch_match));
  ks->patch_match_ms = watch.ElapsedMs();
  run->timing.Add("patch_match", ks->patch_match_ms);
  r.depth = ApplyCostLimit(pm.depth, pm.cost, o.filter.max_cost);
  r.photometric = r.depth;
  r.normal = pm.normal;
  if (o.geom_consistency) {  // the geometric pass starts from the planes (depth and normal)
    r.pm = std::move(pm);
    r.pm.cost = Image<float>();
  }
  ks->estimated_pixels = ComputeDepthStats(r.depth).valid;
  // Frames before the earliest source of this keyframe are not needed again.
  size_t keep_from = posed;
  for (const ViewCandidate& v : views) keep_from = std::min(keep_from, v.index);
  for (auto it = run->cache.begin(); it != run->cache.end() && it->first < keep_from;) it = run->cache.erase(it);
  return r;
}

// Keyframes in sequence: each next keyframe where the baseline ratio to the last reaches the threshold.
Expected<std::vector<MvsKeyResult>> MvsAllKeyframes(MvsRun* run) {
  const MvsDepthOptions& o = run->o;
  std::vector<MvsKeyResult> keys;
  double scene_depth = std::sqrt(o.min_depth_m * o.max_depth_m);
  if (!run->sparse.empty()) {  // the first keyframe's scene depth: the median depth of the sparse points it sees
    std::vector<double> z;
    const Rigid3d cam_from_world = run->poses[0].Inverse();
    for (const Eigen::Vector3d& p : MvsVisibleSparse(*run, run->poses[0])) z.push_back((cam_from_world * p).z());
    if (z.size() >= 5) {
      std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2), z.end());
      scene_depth = std::clamp(z[z.size() / 2], o.min_depth_m, o.max_depth_m);
    }
  }
  std::vector<Eigen::Vector3d> prev_points;
  Progress progress("mvs_depth", run->frames.size(), o.progress ? o.progress : SilentProgress());
  size_t last = 0;
  for (size_t i = 0; i < run->frames.size(); ++i) {
    if (!keys.empty() && TranslationDistance(run->poses[last], run->poses[i]) <
                             o.keyframe_baseline_ratio * scene_depth)
      continue;
    MvsKeyframeSummary ks;
    SEMSLAM_ASSIGN_OR_RETURN(MvsKeyResult r, MvsKeyframe(run, i, prev_points, scene_depth, &ks));
    if (const double med = MvsMedianDepth(r.depth); med > 0) {
      scene_depth = med;
      prev_points = PointsFromDepth(r.depth, run->camera, run->poses[i], 8);
    }
    run->summary.keyframes.push_back(std::move(ks));
    keys.push_back(std::move(r));
    last = i;
    if (!progress.Step(i + 1 - progress.done())) return Status(StatusCode::kCancelled, "mvs_depth: cancelled");
  }
  return keys;
}

// The maps (`photometric` or the current `depth`) of up to neighbour_keyframes keyframes either side of k.
std::vector<PosedDepth> MvsNeighbourMaps(const MvsRun& run, const std::vector<MvsKeyResult>& keys, size_t k,
                                         bool photometric) {
  const auto n = static_cast<size_t>(run.o.neighbour_keyframes);
  std::vector<PosedDepth> others;
  const size_t lo = k >= n ? k - n : 0, hi = std::min(keys.size() - 1, k + n);
  for (size_t j = lo; j <= hi; ++j)
    if (j != k)
      others.push_back({photometric ? keys[j].photometric : keys[j].depth, run.camera, run.poses[keys[j].posed]});
  return others;
}

// The geometric-consistency pass (geom_consistency): each keyframe's PatchMatch again from its
// photometric planes, with the neighbouring keyframes' photometric maps as a cost term; the cost
// limit then applies to its photometric cost. Source images evicted since are read again.
Status MvsGeometricAll(MvsRun* run, std::vector<MvsKeyResult>* keys) {
  const MvsDepthOptions& o = run->o;
  if (!o.geom_consistency || keys->size() < 2) return Status::Ok();
  for (size_t k = 0; k < keys->size(); ++k) {
    MvsKeyResult& key = (*keys)[k];
    if (key.sources.empty()) continue;
    const std::vector<PosedDepth> neighbours = MvsNeighbourMaps(*run, *keys, k, true);
    SEMSLAM_ASSIGN_OR_RETURN(const MvsCachedImage* ref, MvsImageAt(run, key.posed));
    std::vector<MvsImage> sources;
    for (const size_t s : key.sources) {
      SEMSLAM_ASSIGN_OR_RETURN(const MvsCachedImage* im, MvsImageAt(run, s));
      sources.push_back(im->image);
    }
    Stopwatch watch;
    SEMSLAM_ASSIGN_OR_RETURN(PatchMatchResult pm, RunPatchMatchGeometric(ref->image, sources, key.domain,
                                                                         o.patch_match, key.pm, neighbours));
    run->summary.keyframes[k].geometric_ms = watch.ElapsedMs();
    run->timing.Add("geometric", run->summary.keyframes[k].geometric_ms);
    key.depth = ApplyCostLimit(pm.depth, pm.cost, o.filter.max_cost);
    key.normal = std::move(pm.normal);
    key.pm = PatchMatchResult{};
    size_t keep_from = key.posed;
    for (const size_t s : key.sources) keep_from = std::min(keep_from, s);
    for (auto it = run->cache.begin(); it != run->cache.end() && it->first < keep_from;) it = run->cache.erase(it);
  }
  return Status::Ok();
}

// Geometric consistency of every keyframe against up to neighbour_keyframes keyframes either side.
void MvsFilterAll(MvsRun* run, std::vector<MvsKeyResult>* keys) {
  const MvsDepthOptions& o = run->o;
  std::vector<DepthImage> filtered(keys->size());
  for (size_t k = 0; k < keys->size(); ++k) {
    ScopedTimer t(&run->timing, "filter");
    const std::vector<PosedDepth> others = MvsNeighbourMaps(*run, *keys, k, false);
    const Camera& camera = run->camera;
    const PosedDepth ref{(*keys)[k].depth, camera, run->poses[(*keys)[k].posed]};
    if (others.size() < static_cast<size_t>(o.filter.min_consistent_views)) {
      run->summary.warnings.push_back(fmt::format(
          "frame {}: {} neighbouring keyframes, fewer than min_consistent_views {}: depth kept after the cost limit "
          "only", run->summary.keyframes[k].frame, others.size(), o.filter.min_consistent_views));
      filtered[k] = ref.depth;
    } else {
      filtered[k] = FilterGeometricConsistency(ref, others, o.filter);
    }
  }
  for (size_t k = 0; k < keys->size(); ++k) {
    (*keys)[k].depth = std::move(filtered[k]);
    run->summary.keyframes[k].consistent_pixels = ComputeDepthStats((*keys)[k].depth).valid;
    for (size_t i = 0; i < (*keys)[k].depth.num_pixels(); ++i)
      if (!((*keys)[k].depth.data()[i] > 0))
        for (int c = 0; c < 3; ++c) (*keys)[k].normal.data()[i * 3 + c] = 0.0f;
  }
}

Status MvsWriteMaps(MvsRun* run, const std::vector<MvsKeyResult>& keys) {
  ScopedTimer t(&run->timing, "write");
  const fs::path depth_dir = run->o.out_dir / "depth", normal_dir = run->o.out_dir / "normal";
  std::error_code ec;
  fs::create_directories(depth_dir, ec);
  fs::create_directories(normal_dir, ec);
  if (ec) return Status(StatusCode::kIoError, fmt::format("cannot create {}: {}", depth_dir.string(), ec.message()));
  for (size_t k = 0; k < keys.size(); ++k) {
    const std::string& name = run->summary.keyframes[k].frame;
    SEMSLAM_RETURN_IF_ERROR(io::WriteFloatPfm(depth_dir / (name + ".pfm"), keys[k].depth));
    SEMSLAM_RETURN_IF_ERROR(io::WriteFloatPfm(normal_dir / (name + ".pfm"), keys[k].normal));
  }
  run->summary.outputs.push_back(depth_dir);
  run->summary.outputs.push_back(normal_dir);
  return Status::Ok();
}

// posed_rgbd/: the keyframes as a posed RGB-D dataset (their colour, a link to depth/<frame>.pfm,
// K.txt, poses.txt), so fuse_tsdf meshes the maps through the dataset layer (no second TSDF here).
Status MvsWritePosedRgbd(MvsRun* run, const std::vector<MvsKeyResult>& keys) {
  if (keys.empty()) return Status::Ok();
  ScopedTimer t(&run->timing, "write");
  std::vector<datasets::PosedRgbdView> views;
  for (size_t k = 0; k < keys.size(); ++k) {
    const std::string& name = run->summary.keyframes[k].frame;
    views.push_back({name, keys[k].color, run->o.out_dir / "depth" / (name + ".pfm"), run->poses[keys[k].posed]});
  }
  const fs::path dir = run->o.out_dir / "posed_rgbd";
  SEMSLAM_RETURN_IF_ERROR(datasets::WritePosedRgbdFolder(dir, run->camera, views));
  run->summary.outputs.push_back(dir);
  return Status::Ok();
}

Status MvsEvaluate(MvsRun* run, const std::vector<MvsKeyResult>& keys) {
  if (!run->o.evaluate || !run->source || !run->source->has_depth()) return Status::Ok();
  std::vector<eval::DepthMetrics> per;
  std::vector<std::string> names;
  datasets::ReadOptions ro;
  ro.color = false;
  ro.imu = false;
  for (size_t k = 0; k < keys.size(); ++k) {
    SEMSLAM_ASSIGN_OR_RETURN(const RgbdFrame f, run->source->Read(run->frames[keys[k].posed].index, ro));
    SEMSLAM_ASSIGN_OR_RETURN(const eval::DepthMetrics m, eval::ComputeDepthMetrics(keys[k].depth, f.depth));
    per.push_back(m);
    names.push_back(run->summary.keyframes[k].frame);
  }
  const eval::DepthMetrics p = eval::PoolDepthMetrics(per);
  MvsDepthMetricsSummary& s = run->summary.metrics;
  s = {true, p.within_fraction(), p.outlier_rate(), p.rmse_m(), p.mean_abs_m(), p.density(), p.abs_rel(),
       p.delta_1_25(), p.evaluated_pixels};
  const io::ResultTable table = eval::DepthMetricsTable(names, per);
  for (const char* ext : {".md", ".csv", ".json"}) {
    const fs::path path = run->o.out_dir / (std::string("depth_metrics") + ext);
    SEMSLAM_RETURN_IF_ERROR(table.Write(path));
    run->summary.outputs.push_back(path);
  }
  return Status::Ok();
}

// fused.ply: the filtered maps fused (mvs::FuseDepthMaps), a binary PLY with normals and colour.
Expected<PointCloud> MvsFuse(MvsRun* run, const std::vector<MvsKeyResult>& keys) {
  if (!run->o.fuse) return PointCloud{};
  ScopedTimer t(&run->timing, "fuse");
  std::vector<FusionView> views;
  for (const MvsKeyResult& k : keys)
    views.push_back({k.depth, k.normal, k.color, run->camera, run->poses[k.posed], {}});
  SetSequenceNeighbours(&views, run->o.fusion.neighbour_keyframes);
  SEMSLAM_ASSIGN_OR_RETURN(PointCloud cloud, FuseDepthMaps(views, run->o.fusion));
  run->summary.fused_points = cloud.num_vertices();
  const fs::path path = run->o.out_dir / "fused.ply";
  io::PlyWriteOptions ply;
  ply.comment = "semslam mvs_depth fused cloud";
  if (const MvsGeoSummary& g = run->summary.geo; g.georeferenced)  // the cloud is in local ENU at the origin
    ply.comment += fmt::format("; local ENU (x east, y north, z up) at WGS84 lat {:.10f} lon {:.10f} alt {:.4f}",
                               g.origin.lat_deg, g.origin.lon_deg, g.origin.alt_m);
  SEMSLAM_RETURN_IF_ERROR(io::WritePly(path, cloud, ply));
  run->summary.outputs.push_back(path);
  if (cloud.num_vertices() == 0)
    run->summary.warnings.push_back("fused.ply is empty: no pixel is consistent across fusion.min_num_pixels pixels");
  return cloud;
}

// COLMAP's dense layout under out_dir (images/, sparse/, stereo/).
Status MvsWriteColmapLayout(MvsRun* run, const std::vector<MvsKeyResult>& keys, const PointCloud& cloud) {
  if (!run->o.colmap_layout || keys.empty()) return Status::Ok();
  ScopedTimer t(&run->timing, "write");
  std::vector<ColmapDenseView> views;
  for (const MvsKeyResult& k : keys) {
    const MvsPosedFrame& f = run->frames[k.posed];
    ColmapDenseView v;
    v.image_name = run->source ? f.name + ".png" : f.image_name;
    v.photometric = k.photometric;
    v.geometric = k.depth;
    v.normal = k.normal;
    v.camera = run->camera;
    v.world_from_cam = f.pose;
    // The undistorted image where the workspace's camera is distorted (the layout's camera is pinhole).
    if (run->source || run->workspace.undistortion.active())
      v.color = k.color;
    else
      v.source_image = f.image;
    views.push_back(std::move(v));
  }
  SEMSLAM_RETURN_IF_ERROR(WriteColmapDenseWorkspace(run->o.out_dir, views, cloud, run->o.colmap_max_points));
  for (const char* d : {"images", "sparse", "stereo"}) run->summary.outputs.push_back(run->o.out_dir / d);
  return Status::Ok();
}

}  // namespace

Status MvsDepthOptions::Check() const {
  if (dataset.empty() == workspace.empty())
    return InvalidArgument("give one input: --dataset (a semslam dataset folder) or --workspace (a COLMAP "
                           "workspace)");
  if (out_dir.empty()) return InvalidArgument("--out is required (the output folder)");
  if (!(min_depth_m > 0 && max_depth_m > min_depth_m && std::isfinite(max_depth_m)))
    return InvalidArgument(fmt::format("--min_depth_m {} / --max_depth_m {}: expected 0 < min < max", min_depth_m,
                                       max_depth_m));
  if (!(keyframe_baseline_ratio >= 0)) return InvalidArgument("--keyframe_baseline_ratio must be >= 0");
  if (!(max_time_diff_s >= 0)) return InvalidArgument("--max_time_diff_s must be >= 0");
  if (neighbour_keyframes < 1) return InvalidArgument("--neighbour_keyframes must be at least 1");
  if (geo.empty() && !geo_origin.empty()) return InvalidArgument("--geo_origin needs --geo (the fix file)");
  if (!geo.empty()) SEMSLAM_RETURN_IF_ERROR(geo_align.Check());
  SEMSLAM_RETURN_IF_ERROR(views.Check());
  SEMSLAM_RETURN_IF_ERROR(patch_match.Check());
  SEMSLAM_RETURN_IF_ERROR(fusion.Check());
  return filter.Check();
}

Expected<MvsDepthSummary> RunMvsDepth(const MvsDepthOptions& options) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  Stopwatch total;
  MvsRun run{options, nullptr, {}, {}, {}, {}, {}, {}, {}, {}, {}};
  SEMSLAM_RETURN_IF_ERROR(MvsOpen(&run));
  SEMSLAM_RETURN_IF_ERROR(MvsGeoReference(&run));
  SEMSLAM_ASSIGN_OR_RETURN(std::vector<MvsKeyResult> keys, MvsAllKeyframes(&run));
  SEMSLAM_RETURN_IF_ERROR(MvsGeometricAll(&run, &keys));
  run.cache.clear();
  MvsFilterAll(&run, &keys);
  SEMSLAM_RETURN_IF_ERROR(MvsWriteMaps(&run, keys));
  SEMSLAM_RETURN_IF_ERROR(MvsWritePosedRgbd(&run, keys));
  SEMSLAM_RETURN_IF_ERROR(MvsWriteGeoJson(&run));
  SEMSLAM_ASSIGN_OR_RETURN(const PointCloud cloud, MvsFuse(&run, keys));
  SEMSLAM_RETURN_IF_ERROR(MvsWriteColmapLayout(&run, keys, cloud));
  SEMSLAM_RETURN_IF_ERROR(MvsEvaluate(&run, keys));
  for (const std::string& stage : run.timing.Stages())
    run.summary.timings.emplace_back(stage, run.timing.Summary(stage));
  for (const std::string& w : run.summary.warnings) SEMSLAM_LOG_WARN("{}", w);
  run.summary.total_s = total.ElapsedSeconds();
  return std::move(run.summary);
}

}  // namespace semslam::mvs
