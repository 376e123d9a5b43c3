#include "semslam/pipeline/view_scene_tool.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "semslam/core/file_util.h"
#include "semslam/core/label_set.h"
#include "semslam/core/logging.h"
#include "semslam/eval/reconstruction_distance.h"
#include "semslam/io/ply.h"
#include "semslam/io/object_map_io.h"
#include "semslam/io/trajectory_io.h"
#include "semslam/mapping/decimate.h"
#include "semslam/pipeline/staged_output.h"


namespace semslam::pipeline {
namespace {

namespace fs = std::filesystem;


std::string ViewBase64(const void* data, size_t size) {
  static constexpr char kTable[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  for (size_t i = 0; i < size; i += 3) {
    const uint32_t b = (uint32_t{p[i]} << 16) | (i + 1 < size ? uint32_t{p[i + 1]} << 8 : 0u) |
                       (i + 2 < size ? uint32_t{p[i + 2]} : 0u);
    out += kTable[(b >> 18) & 63];
    out += kTable[(b >> 12) & 63];
    out += i + 1 < size ? kTable[(b >> 6) & 63] : '=';
    out += i + 2 < size ? kTable[b & 63] : '=';
  }
  return out;
}

template <typename T>
std::string ViewArray(const std::vector<T>& v) {
  return ViewBase64(v.data(), v.size() * sizeof(T));
}

// The geometry as the page reads it (little-endian arrays, base64): float32 xyz, uint8 rgb,
// uint16 labels, uint8 confidence (x255), uint32 instances, uint32 triangle indices.
nlohmann::json ViewGeometry(const Mesh& m) {
  std::vector<float> xyz;
  xyz.reserve(3 * m.num_vertices());
  for (const auto& p : m.vertices) xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
  nlohmann::json j = {{"n", m.num_vertices()}, {"positions", ViewArray(xyz)}};
  if (m.has_colors()) {
    std::vector<uint8_t> rgb;
    for (const auto& c : m.colors) rgb.insert(rgb.end(), c.begin(), c.end());
    j["colors"] = ViewArray(rgb);
  }
  if (m.has_labels()) j["labels"] = ViewArray(m.labels);
  if (m.has_confidences()) {
    std::vector<uint8_t> conf;
    for (const float c : m.confidences)
      conf.push_back(static_cast<uint8_t>(std::lround(std::clamp(c, 0.0f, 1.0f) * 255.0f)));
    j["confidences"] = ViewArray(conf);
  }
  if (m.has_instances()) j["instances"] = ViewArray(m.instances);
  if (!m.faces.empty()) {
    std::vector<uint32_t> idx;
    for (const auto& t : m.faces) idx.insert(idx.end(), t.begin(), t.end());
    j["indices"] = ViewArray(idx);
  }
  return j;
}

// A trajectory's positions, and up to kViewFrustums of its poses (evenly spaced) as
// [x, y, z, qw, qx, qy, qz] for the page's camera frustums.
constexpr size_t kViewFrustums = 40;
Expected<nlohmann::json> ViewTrajectory(const fs::path& path, const std::string& name, const std::string& color) {
  SEMSLAM_ASSIGN_OR_RETURN(Trajectory t, io::ReadTrajectory(path));
  std::vector<float> xyz;
  for (const auto& pose : t.poses())
    for (int k = 0; k < 3; ++k) xyz.push_back(static_cast<float>(pose.translation[k]));
  nlohmann::json frustums = nlohmann::json::array();
  const size_t step = std::max<size_t>(1, (t.size() + kViewFrustums - 1) / kViewFrustums);
  for (size_t i = 0; i < t.size(); i += step) {
    const Rigid3d& pose = t.poses()[i];
    const Eigen::Quaterniond& q = pose.rotation;
    frustums.push_back({pose.translation.x(), pose.translation.y(), pose.translation.z(), q.w(), q.x(), q.y(), q.z()});
  }
  return nlohmann::json{
      {"name", name}, {"file", path.string()}, {"color", color}, {"positions", xyz}, {"frustums", frustums}};
}

// objects.json (io/object_map_io.h): each object's box, class and score; the colour is its class's
// in the page's label set (by name), else the page picks one.
Expected<nlohmann::json> ViewObjects(const fs::path& path, const LabelSet& labels) {
  SEMSLAM_ASSIGN_OR_RETURN(const io::ObjectMapFile map, io::ReadObjectMapJson(path));
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& o : map.objects) {
    nlohmann::json j = {{"id", o.id},
                        {"class", o.class_name},
                        {"score", o.score},
                        {"center", {o.box.center.x(), o.box.center.y(), o.box.center.z()}},
                        {"size", {o.box.size.x(), o.box.size.y(), o.box.size.z()}},
                        {"yaw", o.box.yaw},
                        {"dynamic", o.dynamic}};
    if (const LabelInfo* info = labels.FindByName(o.class_name)) j["rgb"] = info->rgb;
    objects.push_back(std::move(j));
  }
  return objects;
}

// Error of each mesh vertex: the distance (metres) of the nearest sample of eval_completeness's
// rec_accuracy.ply (its distance to GT is stored as the vertex confidence).
Expected<std::vector<float>> ViewErrors(const fs::path& eval_dir, const Mesh& mesh) {
  const fs::path path = eval_dir / "rec_accuracy.ply";
  SEMSLAM_ASSIGN_OR_RETURN(PointCloud samples, io::ReadPly(path));
  if (!samples.has_confidences() || samples.num_vertices() == 0)
    return InvalidArgument(fmt::format("view_scene: {} has no per-sample distances (vertex confidence)", path.string()));
  samples.faces.clear();
  SEMSLAM_ASSIGN_OR_RETURN(auto index, eval::SurfaceDistance::Build(samples, eval::SurfaceKind::kCloud));
  const auto query = index->Query(mesh.vertices);
  std::vector<float> errors(mesh.num_vertices());
  for (size_t i = 0; i < errors.size(); ++i) errors[i] = samples.confidences[query.nearest[i]];
  return errors;
}

// labels.csv: --labels, else the one beside the mesh (fuse_tsdf writes it), else the indoor set.
Expected<LabelSet> ViewLabels(const ViewSceneOptions& o) {
  if (!o.labels.empty()) return LabelSet::ReadCsv(o.labels);
  const fs::path beside = o.mesh.parent_path() / "labels.csv";
  if (fs::exists(beside)) return LabelSet::ReadCsv(beside);
  return IndoorLabelSet();
}

// The bundle: --bundle, else view_scene_web/viewer.js beside the executable (the build puts it there).
Expected<fs::path> ViewBundle(const ViewSceneOptions& o) {
  fs::path path = o.bundle;
  if (path.empty()) {
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    path = (ec ? fs::path(".") : exe.parent_path()) / "view_scene_web" / "viewer.js";
  }
  if (!fs::exists(path))
    return Status(StatusCode::kNotFound,
                  fmt::format("view_scene: the page bundle {} is absent: it is built from tools/view_scene/web with "
                              "Node (npm ci && npm run build there, then re-run cmake), or pass --bundle",
                              path.string()));
  return path;
}

constexpr const char* kViewHtml = R"(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>view_scene: loading</title>
<style>
html,body{margin:0;height:100%;font:13px sans-serif;background:#202020;color:#ddd}
#view{position:absolute;left:0;top:0;right:260px;bottom:24px}
#side{position:absolute;top:0;right:0;width:252px;bottom:24px;overflow:auto;padding:4px;background:#2a2a2a}
#info{position:absolute;left:0;right:0;bottom:0;height:20px;padding:2px 6px;background:#111}
.row{display:block;white-space:nowrap}.swatch{display:inline-block;width:12px;height:12px;margin:0 4px;vertical-align:middle}
button,select{margin:2px}
</style></head><body>
<div id="view"></div>
<div id="side">
<div>colour <select id="mode"><option value="rgb">RGB</option><option value="class">class</option>
<option value="confidence">confidence</option><option value="instance">instance</option>
<option value="error">error</option></select></div>
<div><button id="preset-top" title="t">top</button><button id="preset-front" title="f">front</button>
<button id="preset-oblique" title="r">oblique</button><button id="screenshot">screenshot</button></div>
<div id="summary"></div><h4>classes</h4><div id="legend"></div><h4>objects</h4><div id="objects"></div></div>
<div id="info">click a surface point for its class, confidence and instance; shift-click two points for their distance; drag to orbit, right-drag to pan, wheel to zoom</div>
<script src="scene.js"></script>
<script src="viewer.js"></script>
</body></html>
)";

// The moving-camera stand-in of `shown` into scene["moving_mesh"], with its error colours;
// nothing when `shown` is small enough already. Decimated to moving_faces with the mesh border
// free to move along itself (scan edges and holes would otherwise hold the budget up), first with
// the label rule and border turns up to 15 deg, then, where that still holds the budget up,
// without the label rule and with any collapse along the border.
Status ViewAddMovingMesh(const ViewSceneOptions& o, const Mesh& shown, nlohmann::json* scene,
                         ViewSceneSummary* summary) {
  if (o.moving_faces == 0 || shown.num_faces() <= o.moving_faces) return Status::Ok();
  mapping::DecimateOptions dec;
  dec.target_faces = o.moving_faces;
  dec.keep_mesh_border = false;
  dec.max_aspect_ratio = 6.0;
  SEMSLAM_ASSIGN_OR_RETURN(Mesh moving, mapping::DecimateMesh(shown, dec));
  if (moving.num_faces() > o.moving_faces) {
    dec.keep_label_boundaries = false;
    dec.max_border_turn_deg = 180.0;
    dec.max_aspect_ratio = 10.0;
    SEMSLAM_ASSIGN_OR_RETURN(moving, mapping::DecimateMesh(moving, dec));
  }
  (*scene)["moving_mesh"] = ViewGeometry(moving);
  if (!o.eval.empty()) {
    SEMSLAM_ASSIGN_OR_RETURN(const std::vector<float> errors, ViewErrors(o.eval, moving));
    (*scene)["moving_mesh"]["errors"] = ViewArray(errors);
  }
  summary->moving_faces = moving.num_faces();
  return Status::Ok();
}

// The mesh (decimated to max_faces) and its error colours into scene["mesh"], and its
// moving-camera stand-in.
Status ViewAddMesh(const ViewSceneOptions& o, nlohmann::json* scene, ViewSceneSummary* summary) {
  SEMSLAM_ASSIGN_OR_RETURN(Mesh mesh, io::ReadPly(o.mesh));
  if (mesh.num_faces() == 0)
    return InvalidArgument(fmt::format("view_scene: --mesh {} has no faces (a point cloud goes to --points)",
                                       o.mesh.string()));
  mapping::DecimateOptions dec;
  dec.target_faces = mesh.num_faces() > o.max_faces ? o.max_faces : 0;
  dec.min_component_faces = o.min_component_faces;
  mapping::DecimateSummary dec_summary;
  SEMSLAM_ASSIGN_OR_RETURN(Mesh shown, mapping::DecimateMesh(mesh, dec, &dec_summary));
  (*scene)["mesh"] = ViewGeometry(shown);
  if (!o.eval.empty()) {
    SEMSLAM_ASSIGN_OR_RETURN(const std::vector<float> errors, ViewErrors(o.eval, shown));
    (*scene)["mesh"]["errors"] = ViewArray(errors);
    (*scene)["error_max_m"] = o.error_max_m;
  }
  summary->mesh_faces = mesh.num_faces();
  summary->shown_faces = shown.num_faces();
  summary->shown_vertices = shown.num_vertices();
  return ViewAddMovingMesh(o, shown, scene, summary);
}

// The point cloud (every n-th point above max_points) into scene["points"].
Status ViewAddPoints(const ViewSceneOptions& o, nlohmann::json* scene, ViewSceneSummary* summary) {
  SEMSLAM_ASSIGN_OR_RETURN(PointCloud cloud, io::ReadPly(o.points));
  cloud.faces.clear();
  cloud.face_labels.clear();
  const size_t stride = std::max<size_t>(1, (cloud.num_vertices() + o.max_points - 1) / std::max<size_t>(1, o.max_points));
  PointCloud sub = cloud;
  if (stride > 1) {
    Mesh picked;
    for (size_t i = 0; i < cloud.num_vertices(); i += stride) {
      picked.vertices.push_back(cloud.vertices[i]);
      if (cloud.has_colors()) picked.colors.push_back(cloud.colors[i]);
      if (cloud.has_labels()) picked.labels.push_back(cloud.labels[i]);
      if (cloud.has_confidences()) picked.confidences.push_back(cloud.confidences[i]);
      if (cloud.has_instances()) picked.instances.push_back(cloud.instances[i]);
    }
    sub = std::move(picked);
  }
  (*scene)["points"] = ViewGeometry(sub);
  summary->shown_points = sub.num_vertices();
  return Status::Ok();
}

Expected<nlohmann::json> ViewUpAxis(const std::string& name) {
  const bool negative = !name.empty() && name[0] == '-';
  const std::string axis = negative ? name.substr(1) : name;
  const double sign = negative ? -1.0 : 1.0;
  if (axis == "x") return nlohmann::json::array({sign, 0.0, 0.0});
  if (axis == "y") return nlohmann::json::array({0.0, sign, 0.0});
  if (axis == "z") return nlohmann::json::array({0.0, 0.0, sign});
  return InvalidArgument("view_scene: --up must be x, y, z, -x, -y or -z, got '" + name + "'");
}

nlohmann::json ViewSummaryJson(const ViewSceneSummary& s) {
  return {{"mesh_faces", s.mesh_faces},     {"shown_faces", s.shown_faces},     {"shown_vertices", s.shown_vertices},
          {"shown_points", s.shown_points}, {"shown_objects", s.shown_objects}, {"moving_faces", s.moving_faces}};
}

// Writes index.html, viewer.js, scene.js and run.json into `dir`.
Expected<ViewSceneSummary> ViewWrite(const ViewSceneOptions& o, const fs::path& dir, const ToolContext& ctx) {
  SEMSLAM_ASSIGN_OR_RETURN(const fs::path bundle, ViewBundle(o));
  SEMSLAM_ASSIGN_OR_RETURN(const LabelSet labels, ViewLabels(o));
  ViewSceneSummary summary;
  SEMSLAM_ASSIGN_OR_RETURN(const nlohmann::json up, ViewUpAxis(o.up));
  nlohmann::json scene = {{"up", up}, {"trajectories", nlohmann::json::array()}};
  if (!o.mesh.empty()) SEMSLAM_RETURN_IF_ERROR(ViewAddMesh(o, &scene, &summary));
  if (!o.points.empty()) SEMSLAM_RETURN_IF_ERROR(ViewAddPoints(o, &scene, &summary));
  nlohmann::json classes = nlohmann::json::array();
  for (const auto& l : labels.labels()) classes.push_back({{"id", l.id}, {"name", l.name}, {"rgb", l.rgb}});
  scene["classes"] = classes;
  if (!o.objects.empty()) {
    SEMSLAM_ASSIGN_OR_RETURN(scene["objects"], ViewObjects(o.objects, labels));
    summary.shown_objects = scene["objects"].size();
  }
  if (!o.trajectory.empty()) {
    SEMSLAM_ASSIGN_OR_RETURN(auto t, ViewTrajectory(o.trajectory, "estimate", "#ff8800"));
    scene["trajectories"].push_back(t);
  }
  if (!o.gt_trajectory.empty()) {
    SEMSLAM_ASSIGN_OR_RETURN(auto t, ViewTrajectory(o.gt_trajectory, "ground truth", "#33dd33"));
    scene["trajectories"].push_back(t);
  }
  SEMSLAM_ASSIGN_OR_RETURN(const std::string bundle_text, ReadFileToString(bundle));
  SEMSLAM_RETURN_IF_ERROR(AtomicWriteString(dir / "viewer.js", bundle_text));
  SEMSLAM_RETURN_IF_ERROR(AtomicWriteString(dir / "scene.js", "window.SEMSLAM_SCENE = " + scene.dump() + ";\n"));
  SEMSLAM_RETURN_IF_ERROR(AtomicWriteString(dir / "index.html", kViewHtml));
  const nlohmann::json run = {
      {"tool", ctx.tool}, {"version", Version()}, {"command_line", ctx.command_line},
      {"inputs", {{"mesh", o.mesh.string()}, {"points", o.points.string()}, {"trajectory", o.trajectory.string()},
                  {"gt_trajectory", o.gt_trajectory.string()}, {"labels", o.labels.string()}, {"eval", o.eval.string()},
                  {"objects", o.objects.string()}, {"bundle", bundle.string()}}},
      {"options", {{"max_faces", o.max_faces}, {"moving_faces", o.moving_faces}, {"max_points", o.max_points},
                   {"min_component_faces", o.min_component_faces},
                   {"error_max_m", o.error_max_m}, {"up", o.up}}},
      {"results", ViewSummaryJson(summary)}};
  SEMSLAM_RETURN_IF_ERROR(AtomicWriteString(dir / "run.json", run.dump(2) + "\n"));
  return summary;
}

}  // namespace

Expected<ViewSceneSummary> RunViewScene(const ViewSceneOptions& o, const ToolContext& ctx) {
  if (o.mesh.empty() && o.points.empty()) return InvalidArgument("view_scene: give --mesh or --points (or both)");
  if (o.max_faces == 0) return InvalidArgument("view_scene: --max_faces must be >= 1");
  if (!(o.error_max_m > 0.0)) return InvalidArgument("view_scene: --error_max_m must be > 0");
  SEMSLAM_ASSIGN_OR_RETURN(auto stage, StagedOutput::Begin(o.out, ctx.cleanup));
  SEMSLAM_ASSIGN_OR_RETURN(const ViewSceneSummary summary, ViewWrite(o, stage->staging(), ctx));
  SEMSLAM_RETURN_IF_ERROR(stage->Publish());
  if (!ctx.quiet)
    fmt::print("view_scene: {} of {} faces, {} points shown -> {}\n", summary.shown_faces, summary.mesh_faces,
               summary.shown_points, (o.out / "index.html").string());
  return summary;
}

}  // namespace semslam::pipeline
