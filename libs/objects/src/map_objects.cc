#include "semslam/objects/map_objects.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <map>
#include <set>
#include <optional>

#include <fmt/format.h>

#include "semslam/core/label_set.h"
#include "semslam/core/logging.h"
#include "semslam/io/object_map_io.h"
#include "semslam/io/ply.h"
#include "semslam/io/segmentation_folder.h"
#include "semslam/mapping/fuse_tsdf.h"

namespace semslam::objects {
namespace {

namespace fs = std::filesystem;

// Everything one run accumulates over the frames.
struct MapObjectsState {
  std::optional<io::SegmentationFolderReader> folder;
  LabelSet label_set;
  std::vector<bool> is_object;
  std::vector<bool> is_support;  // support_classes (the floor)
  SupportHeight floor;
  std::map<int64_t, SupportEvidence> support;  // per map object id
  std::map<std::string, std::vector<double>> scores;  // frame name -> detection score per instance id
  std::vector<std::string> frame_names;
  std::vector<io::TrackedBox> tracked;
  std::optional<double> last_stamp;
  std::vector<float> depth;
  // Per map object: the farthest its tracks' filtered centres were outside its box (metres).
  std::map<int64_t, double> outside_m;
  // Per map object: the frames in which the depth saw through where its points are.
  std::map<int64_t, int> vacated_frames;
  // Per frame (index into frame_names): (instance id, map object id) of its observations.
  std::vector<std::vector<std::pair<uint16_t, int64_t>>> frame_objects;
  size_t observations = 0, removed = 0, frames_without_instances = 0;
};

// The frame's stamp: its name when it is a number (TUM-style names), else the frame index / 30.
double MapObjectsStamp(const std::string& name, size_t index) {
  double v = 0;
  const char* end = name.data() + name.size();
  const auto r = std::from_chars(name.data(), end, v);
  if (r.ec == std::errc() && r.ptr == end && std::isfinite(v)) return v;
  return static_cast<double>(index) / 30.0;
}

// Whether a world point is in view: in front of the camera within the depth range, inside the
// image, and not hidden: the depth there is valid and at least the point's depth minus `radius`.
bool MapObjectsPointInView(const Eigen::Vector3d& p_world, double radius, const mapping::FrameInput& in,
                           const std::vector<float>& depth, const MapObjectsOptions& o) {
  const Eigen::Vector3d p = in.world_from_cam.Inverse() * p_world;
  if (!(p.z() > o.min_depth_m) || p.z() > o.max_depth_m + radius) return false;
  const auto uv = in.camera.Project(p);
  if (!uv) return false;
  const int x = static_cast<int>(std::lround(uv->x())), y = static_cast<int>(std::lround(uv->y()));
  if (x < 0 || y < 0 || x >= in.depth->width() || y >= in.depth->height()) return false;
  const float d = depth[static_cast<size_t>(y) * in.depth->width() + x];
  return d > 0 && d >= p.z() - radius - 0.05;
}

Expected<std::vector<bool>> MapObjectsClasses(const MapObjectsOptions& o, const LabelSet& set,
                                              std::vector<std::string>* names) {
  uint16_t max_id = 0;
  for (const auto& l : set.labels()) max_id = std::max(max_id, l.id);
  std::vector<bool> is_object(max_id + 1, o.classes.empty());
  auto resolve = [&](const std::string& name, const char* option) -> Expected<uint16_t> {
    if (const LabelInfo* l = set.FindByName(name)) return l->id;
    return InvalidArgument(fmt::format("--{}: no class '{}' in the segmentation's label set", option, name));
  };
  for (const auto& n : o.classes) {
    SEMSLAM_ASSIGN_OR_RETURN(const uint16_t id, resolve(n, "classes"));
    is_object[id] = true;
  }
  for (const auto& n : o.excluded_classes) {
    if (set.FindByName(n) == nullptr) continue;  // the indoor defaults need not be in a model's set
    is_object[set.FindByName(n)->id] = false;
  }
  if (set.FindById(0) == nullptr) is_object[0] = false;  // id 0 unlabelled unless the set names it
  for (const auto& l : set.labels())
    if (is_object[l.id]) names->push_back(l.name);
  if (names->empty()) return InvalidArgument("map_objects: no object class left (--classes / --excluded_classes)");
  return is_object;
}

// detections.json scores by frame name and instance id (none without detections.json).
Status MapObjectsReadScores(MapObjectsState* st) {
  std::error_code ec;
  if (!fs::exists(st->folder->DetectionsPath(), ec)) return Status::Ok();
  SEMSLAM_ASSIGN_OR_RETURN(const io::SegmentationDetections d, st->folder->ReadDetections());
  for (const auto& f : d.frames) {
    std::vector<double>& s = st->scores[f.name];
    for (const auto& det : f.detections) {
      if (det.instance <= 0 || det.instance > 65535) continue;
      if (s.size() <= static_cast<size_t>(det.instance)) s.resize(det.instance + 1, -1.0);
      s[det.instance] = det.score;
    }
  }
  return Status::Ok();
}

Status MapObjectsOpenFolder(const MapObjectsOptions& o, MapObjectsState* st, MapObjectsSummary* summary) {
  std::error_code ec;
  const fs::path& dir = o.segmentation_dir;
  if (!fs::is_directory(dir, ec))
    return NotFound(fmt::format("--segmentation {}: no such folder (expected a segment output folder with labels/, "
                                "instances/ and labels.csv)", dir.string()));
  if (!fs::is_directory(dir / "instances", ec))
    return NotFound(fmt::format("--segmentation {}: no instances/ folder (map_objects needs instance masks: "
                                "segment with a detection model, or the generator's folder)", dir.string()));
  SEMSLAM_ASSIGN_OR_RETURN(st->folder, io::SegmentationFolderReader::Open(dir));
  st->label_set = IndoorLabelSet();
  if (st->folder->has_label_set()) {
    SEMSLAM_ASSIGN_OR_RETURN(st->label_set, st->folder->ReadLabelSet());
  }
  SEMSLAM_ASSIGN_OR_RETURN(st->is_object, MapObjectsClasses(o, st->label_set, &summary->classes));
  st->is_support.assign(st->is_object.size(), false);
  for (const auto& n : o.support_classes)
    if (const LabelInfo* l = st->label_set.FindByName(n); l != nullptr && l->id < st->is_support.size())
      st->is_support[l->id] = true;  // names absent from the label set are ignored (no floor)
  return MapObjectsReadScores(st);
}

mapping::FuseTsdfOptions MapObjectsFeedOptions(const MapObjectsOptions& o) {
  mapping::FuseTsdfOptions f;
  f.dataset = o.dataset;
  f.layout = o.layout;
  f.trajectory = o.trajectory;
  f.transform = o.transform;
  f.max_pose_time_diff_s = o.max_pose_time_diff_s;
  f.skip_unposed_frames = o.skip_unposed_frames;
  f.skip_bad_frames = o.skip_bad_frames;
  f.labels_dir = o.segmentation_dir;
  f.label_source = mapping::LabelSource::kArgmax;
  f.skip_classes.clear();
  f.frames_without_labels = "skip";
  f.out_dir = o.out_dir;
  f.integrator.min_depth_m = o.min_depth_m;
  f.integrator.max_depth_m = o.max_depth_m;
  f.depth_units_per_metre = o.depth_units_per_metre;
  f.use_color = false;
  f.first_frame = o.first_frame;
  f.stride = o.stride;
  f.max_frames = o.max_frames;
  f.prefetch_frames = o.prefetch_frames;
  f.progress = o.progress;
  return f;
}

// Support evidence of one frame (support.h): the heights of its support-class pixels (every 4th
// pixel in x and y) and, below every map object, the bins it observes.
void MapObjectsSupportEvidence(const MapObjectsOptions& o, const mapping::FrameInput& in, const LabelImage& instances,
                               const std::vector<ObjectObservation>& obs, const FrameAssociation& a,
                               const ObjectMap& map, MapObjectsState* st) {
  if (!o.support.enabled) return;
  const int w = in.depth->width(), h = in.depth->height();
  for (int y = 0; y < h; y += 4)
    for (int x = 0; x < w; x += 4) {
      const uint16_t label = in.labels->at(x, y);
      const float d = st->depth[static_cast<size_t>(y) * w + x];
      if (!(d > 0) || label >= st->is_support.size() || !st->is_support[label]) continue;
      if (const auto p = in.camera.Backproject(Eigen::Vector2d(x, y), d)) st->floor.Add((in.world_from_cam * *p).z());
    }
  const std::optional<double> floor = st->floor.Height();
  for (const MapObject& m : map.objects()) {
    uint16_t own = 0;
    for (size_t i = 0; i < obs.size(); ++i)
      if (a.object_ids[i] == m.id) own = obs[i].instance;
    const double bottom = m.box.center.z() - m.box.size.z() / 2;
    const double lowest = floor ? *floor - o.support.bin_m : bottom - o.support.max_gap_m;
    AddSupportEvidence(m.box, lowest, in.camera, in.world_from_cam, st->depth.data(), *in.labels, instances,
                       st->is_support, own, o.support, &st->support[m.id]);
  }
}

// The written objects' boxes lowered to their supports (support.h): the floor or the points of
// other written objects whose footprints overlap.
void MapObjectsSupportBoxes(const MapObjectsOptions& o, const MapObjectsState& st, ObjectMap* map) {
  if (!o.support.enabled) return;
  const std::optional<double> floor = st.floor.Height();
  std::vector<MapObject>& objects = map->mutable_objects();
  std::vector<OrientedBox3> boxes;
  for (const MapObject& m : objects) boxes.push_back(m.box);
  const auto tall = [](OrientedBox3 b) {  // the footprint as a prism, for the overlap test
    b.center.z() = 0;
    b.size.z() = 1e4;
    return b;
  };
  for (size_t j = 0; j < objects.size(); ++j) {
    if (objects[j].observations < o.min_observations) continue;
    std::vector<const std::vector<Eigen::Vector3f>*> others;
    for (size_t k = 0; k < objects.size(); ++k)
      if (k != j && objects[k].observations >= o.min_observations &&
          IntersectionVolume(tall(boxes[j]), tall(boxes[k])) > 0)
        others.push_back(&objects[k].points);
    const std::optional<double> support = SupportHeightBelow(boxes[j], others, floor, o.support);
    const auto e = st.support.find(objects[j].id);
    if (support && e != st.support.end()) objects[j].box = ExtendToSupport(boxes[j], *support, e->second, o.support);
  }
}

// One frame: observations, map update, tracker step, tracked boxes.
Status MapObjectsFrame(const MapObjectsOptions& o, const mapping::FrameInput& in, const std::string& name,
                       MapObjectsState* st, ObjectMap* map, BoxTracker* tracker, TimingStats* timings) {
  const int frame = static_cast<int>(st->frame_names.size());
  st->frame_names.push_back(name);
  st->frame_objects.emplace_back();
  if (in.labels == nullptr) return Status::Ok();
  std::error_code ec;
  if (!fs::exists(st->folder->InstancesPath(name), ec)) {
    ++st->frames_without_instances;
    return Status::Ok();
  }
  Stopwatch observe_watch;
  const int w = in.depth->width(), h = in.depth->height();
  SEMSLAM_ASSIGN_OR_RETURN(const LabelImage instances,
                           st->folder->ReadInstances(name, w, h, fmt::format("the depth image of frame '{}'", name)));
  st->depth.assign(in.depth->num_pixels(), 0.0f);
  mapping::FilterDepth(*in.depth, nullptr, o.min_depth_m, o.max_depth_m, {}, st->depth.data());
  const std::vector<double> no_scores;
  const auto sit = st->scores.find(name);
  SEMSLAM_ASSIGN_OR_RETURN(
      const std::vector<ObjectObservation> obs,
      ExtractObservations(st->depth.data(), instances, *in.labels, in.confidence,
                          sit == st->scores.end() ? no_scores : sit->second, in.camera, in.world_from_cam,
                          st->is_object, o.observation));
  timings->Add("observe", observe_watch.ElapsedMs());
  st->observations += obs.size();
  Stopwatch associate_watch;
  const FrameAssociation a = map->Update(frame, obs, [&](const MapObject& m) {
    return MapObjectsPointInView(m.box.center, 0.5 * m.box.size.norm(), in, st->depth, o);
  });
  st->removed += a.removed;
  MapObjectsSupportEvidence(o, in, instances, obs, a, *map, st);
  for (const MapObject& m : map->objects()) {
    if (m.last_frame == frame && m.observations == 1) continue;  // created now: nothing to see through yet
    const SeenThroughCount c =
        CountSeenThrough(m.points, in.camera, in.world_from_cam, st->depth.data(), in.depth->width(), in.depth->height());
    if (c.tested >= 10 && static_cast<double>(c.through) >= o.dynamic_vacated_share * static_cast<double>(c.tested))
      ++st->vacated_frames[m.id];
  }
  timings->Add("associate", associate_watch.ElapsedMs());
  Stopwatch track_watch;
  const double stamp = MapObjectsStamp(name, frame);
  const double dt = st->last_stamp ? stamp - *st->last_stamp : 1.0 / 30.0;
  st->last_stamp = stamp;
  std::vector<TrackDetection> dets(obs.size());
  for (size_t i = 0; i < obs.size(); ++i) {
    dets[i] = {obs[i].box, obs[i].label, a.object_ids[i]};
    st->frame_objects.back().emplace_back(obs[i].instance, a.object_ids[i]);
  }
  tracker->Step(dt, dets, [&](const OrientedBox3& b) {
    return MapObjectsPointInView(b.center, 0.5 * b.size.norm(), in, st->depth, o);
  });
  for (const Track& t : tracker->tracks()) {
    if (!t.confirmed || !t.updated) continue;
    const LabelInfo* l = st->label_set.FindById(static_cast<uint16_t>(t.label));
    st->tracked.push_back({stamp, t.id, l ? l->name : std::to_string(t.label), t.Box()});
    for (MapObject& m : map->mutable_objects()) {
      if (m.id != t.object_id) continue;
      m.track_id = t.id;
      const Eigen::Vector3d d = t.Box().center - m.box.center;
      const Eigen::Vector2d local = Eigen::Rotation2Dd(-m.box.yaw) * d.head<2>();
      const Eigen::Vector3d beyond = (Eigen::Vector3d(local.x(), local.y(), d.z()).cwiseAbs() - m.box.size / 2)
                                         .cwiseMax(0.0);
      double& out = st->outside_m[m.id];
      out = std::max(out, beyond.norm());
    }
  }
  timings->Add("track", track_watch.ElapsedMs());
  return Status::Ok();
}

// dynamic/: a segmentation folder whose labels/<frame>.png mark the pixels of the instances
// associated with dynamic objects (class 1 "dynamic", else 0 "static"), one image per frame used;
// `vio_run --labels OUT/dynamic` ignores their features (its default class is "dynamic" there).
Status MapObjectsWriteDynamicMasks(const MapObjectsOptions& o, const io::ObjectMapFile& file,
                                   const MapObjectsState& st, std::vector<fs::path>* outputs) {
  std::set<int64_t> dynamic;
  for (const auto& r : file.objects)
    if (r.dynamic) dynamic.insert(r.id);
  io::SegmentationManifest manifest;
  manifest.model = "map_objects dynamic objects";
  SEMSLAM_ASSIGN_OR_RETURN(const LabelSet labels,
                           LabelSet::ParseCsv("id,name,r,g,b\n0,static,0,0,0\n1,dynamic,255,0,0\n", "dynamic masks"));
  const fs::path dir = o.out_dir / "dynamic";
  SEMSLAM_ASSIGN_OR_RETURN(const io::SegmentationFolderWriter writer,
                           io::SegmentationFolderWriter::Create(dir, manifest, labels));
  for (size_t f = 0; f < st.frame_names.size(); ++f) {
    std::set<uint16_t> instances;
    for (const auto& [instance, object] : st.frame_objects[f])
      if (dynamic.count(object)) instances.insert(instance);
    std::error_code ec;
    if (!fs::exists(st.folder->InstancesPath(st.frame_names[f]), ec)) continue;  // no instances: no mask
    SEMSLAM_ASSIGN_OR_RETURN(const LabelImage inst, st.folder->ReadInstances(st.frame_names[f]));
    LabelImage mask(inst.width(), inst.height(), 1, 0);
    for (size_t p = 0; p < inst.num_pixels(); ++p) mask.data()[p] = instances.count(inst.data()[p]) ? 1 : 0;
    SEMSLAM_RETURN_IF_ERROR(writer.WriteLabels(st.frame_names[f], mask));
  }
  outputs->push_back(dir);
  return Status::Ok();
}

std::array<uint8_t, 3> MapObjectsColor(int64_t id) {
  // Golden-ratio hues, full saturation.
  const double hue = std::fmod(static_cast<double>(id) * 0.618033988749895, 1.0) * 6.0;
  const int sector = static_cast<int>(hue);
  const double f = hue - sector;
  const uint8_t up = static_cast<uint8_t>(std::lround(255 * f)), down = static_cast<uint8_t>(255 - up);
  switch (sector % 6) {
    case 0: return {255, up, 0};
    case 1: return {down, 255, 0};
    case 2: return {0, 255, up};
    case 3: return {0, down, 255};
    case 4: return {up, 0, 255};
    default: return {255, 0, down};
  }
}

// The co-occurrence CRF over the objects kept (observed at least min_observations times): their
// distributions become the CRF marginals.
Status MapObjectsRefineLabels(const MapObjectsOptions& o, const MapObjectsState& st, ObjectMap* map,
                              MapObjectsSummary* summary) {
  if (o.cooccurrence.empty()) return Status::Ok();
  SEMSLAM_ASSIGN_OR_RETURN(const CooccurrenceTable table, ReadCooccurrenceCsv(o.cooccurrence));
  std::vector<std::string> names(static_cast<size_t>(map->num_classes()));
  for (const auto& l : st.label_set.labels())
    if (l.id < names.size()) names[l.id] = l.name;
  std::vector<MapObject*> kept;
  std::vector<ClassifiedObject> nodes;
  for (MapObject& m : map->mutable_objects()) {
    if (m.observations < o.min_observations) continue;
    kept.push_back(&m);
    nodes.push_back({names[static_cast<size_t>(m.MostProbableClass())], m.box.center, m.log_probs});
  }
  SEMSLAM_ASSIGN_OR_RETURN(const CooccurrenceCrfSummary crf, RefineWithCooccurrence(table, names, o.crf, &nodes));
  for (size_t i = 0; i < kept.size(); ++i) kept[i]->log_probs = nodes[i].log_probs;
  summary->crf_edges = crf.edges;
  summary->crf_relabelled = crf.relabelled;
  return Status::Ok();
}

// objects.json records of the objects kept (observed at least min_observations times).
io::ObjectMapFile MapObjectsRecords(const MapObjectsOptions& o, const ObjectMap& map,
                                    const MapObjectsState& st, std::vector<const MapObject*>* kept) {
  io::ObjectMapFile file;
  for (const MapObject& m : map.objects()) {
    if (m.observations < o.min_observations) continue;
    kept->push_back(&m);
    io::MapObjectRecord r;
    r.id = m.id;
    r.class_id = m.MostProbableClass();
    const LabelInfo* l = st.label_set.FindById(static_cast<uint16_t>(r.class_id));
    r.class_name = l ? l->name : std::to_string(r.class_id);
    r.score = m.Probability(r.class_id);
    for (int c = 0; c < map.num_classes(); ++c) {
      const double p = m.Probability(c);
      const LabelInfo* lc = st.label_set.FindById(static_cast<uint16_t>(c));
      if (p >= 0.01 && lc != nullptr) r.distribution.emplace_back(lc->name, p);
    }
    std::sort(r.distribution.begin(), r.distribution.end(),
              [](const auto& a, const auto& b) { return a.second > b.second; });
    r.box = m.box;
    r.points = static_cast<int64_t>(m.points.size());
    r.first_frame = st.frame_names[m.first_frame];
    r.last_frame = st.frame_names[m.last_frame];
    r.observations = m.observations;
    const auto d = st.outside_m.find(m.id);
    const auto v = st.vacated_frames.find(m.id);
    r.dynamic = (d != st.outside_m.end() && d->second > o.dynamic_displacement_m) ||
                (v != st.vacated_frames.end() && v->second >= o.dynamic_min_frames);
    file.objects.push_back(std::move(r));
  }
  return file;
}

Status MapObjectsWritePlys(const MapObjectsOptions& o, const std::vector<const MapObject*>& kept,
                           std::vector<fs::path>* outputs) {
  io::PlyWriteOptions ply;
  ply.encoding = o.ascii_ply ? io::PlyEncoding::kAscii : io::PlyEncoding::kBinaryLittleEndian;
  ply.comment = "semslam map_objects";
  PointCloud cloud;
  Mesh corners;
  std::vector<std::array<uint32_t, 2>> edges;
  static constexpr std::array<std::array<uint32_t, 2>, 12> kBoxEdges = {
      {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6}, {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}}};
  for (const MapObject* m : kept) {
    const auto color = MapObjectsColor(m->id);
    const uint16_t label = static_cast<uint16_t>(std::max(0, m->MostProbableClass()));
    for (const auto& p : m->points) {
      cloud.vertices.push_back(p);
      cloud.colors.push_back(color);
      cloud.labels.push_back(label);
      cloud.instances.push_back(static_cast<uint32_t>(m->id));
    }
    const uint32_t base = static_cast<uint32_t>(corners.vertices.size());
    for (const auto& c : m->box.Corners()) {
      corners.vertices.push_back(c.cast<float>());
      corners.colors.push_back(color);
      corners.labels.push_back(label);
      corners.instances.push_back(static_cast<uint32_t>(m->id));
    }
    for (const auto& e : kBoxEdges) edges.push_back({base + e[0], base + e[1]});
  }
  SEMSLAM_RETURN_IF_ERROR(io::WritePly(o.out_dir / "objects.ply", cloud, ply));
  SEMSLAM_RETURN_IF_ERROR(io::WritePlyLineSet(o.out_dir / "boxes.ply", corners, edges, ply));
  outputs->push_back(o.out_dir / "objects.ply");
  outputs->push_back(o.out_dir / "boxes.ply");
  return Status::Ok();
}

}  // namespace

Status MapObjectsOptions::Check() const {
  if (dataset.empty()) return InvalidArgument("map_objects: --dataset is required");
  if (segmentation_dir.empty()) return InvalidArgument("map_objects: --segmentation is required");
  if (out_dir.empty()) return InvalidArgument("map_objects: --out is required");
  if (stride == 0) return InvalidArgument("map_objects: --stride must be >= 1");
  if (!(min_depth_m >= 0 && max_depth_m > min_depth_m))
    return InvalidArgument(fmt::format("map_objects: need 0 <= --min_depth_m < --max_depth_m, got {} and {}",
                                       min_depth_m, max_depth_m));
  if (!(dynamic_displacement_m > 0)) return InvalidArgument("map_objects: --dynamic_displacement_m must be > 0");
  if (!(dynamic_vacated_share > 0 && dynamic_vacated_share <= 1))
    return InvalidArgument("map_objects: --dynamic_vacated_share must be in (0, 1]");
  if (dynamic_min_frames < 1) return InvalidArgument("map_objects: --dynamic_min_frames must be >= 1");
  if (min_observations < 1) return InvalidArgument("map_objects: --min_observations must be >= 1");
  if (prefetch_frames < 0) return InvalidArgument("map_objects: --prefetch_frames must be >= 0");
  SEMSLAM_RETURN_IF_ERROR(observation.Check());
  SEMSLAM_RETURN_IF_ERROR(map.Check());
  SEMSLAM_RETURN_IF_ERROR(support.Check());
  if (!cooccurrence.empty()) SEMSLAM_RETURN_IF_ERROR(crf.Check());
  return tracker.Check();
}

Expected<MapObjectsSummary> RunMapObjects(const MapObjectsOptions& o) {
  SEMSLAM_RETURN_IF_ERROR(o.Check());
  Stopwatch total_watch;
  MapObjectsSummary summary;
  MapObjectsState st;
  SEMSLAM_RETURN_IF_ERROR(MapObjectsOpenFolder(o, &st, &summary));
  uint16_t max_id = 0;
  for (const auto& l : st.label_set.labels()) max_id = std::max(max_id, l.id);
  ObjectMap map(o.map, max_id + 1);
  BoxTracker tracker(o.tracker);
  mapping::FuseTsdfOptions feed = MapObjectsFeedOptions(o);
  mapping::FuseTsdfSummary input;
  TimingStats timings;
  SEMSLAM_RETURN_IF_ERROR(mapping::FeedFusionFrames(&feed, "map_objects", &input, &timings,
                                                    [&](const mapping::FrameInput& in, const std::string& name) {
                                                      return MapObjectsFrame(o, in, name, &st, &map, &tracker,
                                                                             &timings);
                                                    })
                              .status());
  summary.layout = input.layout;
  summary.dataset_frames = input.dataset_frames;
  summary.frames_selected = input.frames_selected;
  summary.frames_used = input.frames_fused;
  summary.frames_unposed = input.frames_unposed;
  summary.frames_without_labels = input.frames_without_labels + st.frames_without_instances;
  summary.warnings = input.warnings;
  summary.skipped_frames = input.skipped_frames;
  summary.observations = st.observations;
  summary.objects_removed = st.removed;
  Stopwatch write_watch;
  SEMSLAM_RETURN_IF_ERROR(MapObjectsRefineLabels(o, st, &map, &summary));
  MapObjectsSupportBoxes(o, st, &map);
  std::vector<const MapObject*> kept;
  io::ObjectMapFile file = MapObjectsRecords(o, map, st, &kept);
  summary.objects = file.objects.size();
  for (const auto& r : file.objects) summary.dynamic_objects += r.dynamic;
  summary.tracks = tracker.finished().size();
  for (const Track& t : tracker.tracks()) summary.tracks += t.confirmed;
  if (summary.observations == 0)
    summary.warnings.push_back(fmt::format("no object observation in {} frames (no instance of an object class "
                                           "with at least {} points)", summary.frames_used,
                                           o.observation.min_points));
  SEMSLAM_RETURN_IF_ERROR(io::WriteObjectMapJson(o.out_dir / "objects.json", file));
  SEMSLAM_RETURN_IF_ERROR(io::WriteTracksTxt(o.out_dir / "tracks.txt", st.tracked));
  summary.outputs = {o.out_dir / "objects.json", o.out_dir / "tracks.txt"};
  SEMSLAM_RETURN_IF_ERROR(MapObjectsWritePlys(o, kept, &summary.outputs));
  SEMSLAM_RETURN_IF_ERROR(MapObjectsWriteDynamicMasks(o, file, st, &summary.outputs));
  timings.Add("write", write_watch.ElapsedMs());
  for (const std::string& stage : timings.Stages()) summary.timings.emplace_back(stage, timings.Summary(stage));
  summary.total_s = total_watch.ElapsedSeconds();
  return summary;
}

}  // namespace semslam::objects
