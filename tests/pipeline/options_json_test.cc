// The one to/from-JSON definition per Options / Summary struct (libs/pipeline/src/options_json.h):
// round trips of every tool's options (defaults, hand-changed values, and every leaf changed on
// its own), enum names, the vio config layout against configs/vio/default.yaml,
// the synth layout against SynthOptionsJson, and the summary keys run.json shows today.
#include "options_json.h"

#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "semslam/core/progress.h"
#include "test_paths.h"

namespace semslam {
namespace {

using nlohmann::json;
using pipeline::OptionsJsonError;

// ---------------------------------------------------------------------------------------------
// Helpers

// from_json(to_json(x)) gives x back (compared through its JSON), also through the JSON text.
template <typename T>
void ExpectRoundTrip(const T& x) {
  const json j = x;
  ASSERT_TRUE(j.is_object());
  T y;
  j.get_to(y);
  EXPECT_EQ(json(y), j);
  T z;
  json::parse(j.dump()).get_to(z);
  EXPECT_EQ(json(z), j);
}

// The pointer of every leaf value (nulls of unset optionals and empty containers excluded).
std::vector<json::json_pointer> Leaves(const json& j) {
  std::vector<json::json_pointer> leaves;
  const json flat = j.flatten();
  for (const auto& [pointer, value] : flat.items())
    if (!value.is_null()) leaves.emplace_back(pointer);
  return leaves;
}

// Another valid value of the same JSON type: bools flipped, integers moved by 100 (staying in
// 0..255 for bytes), floats doubled (exact in float and double), strings suffixed.
json Changed(const json& v) {
  if (v.is_boolean()) return !v.get<bool>();
  if (v.is_number_unsigned()) {
    const uint64_t u = v.get<uint64_t>();
    return u < 128 ? u + 100 : u - 100;
  }
  if (v.is_number_integer()) {
    const int64_t i = v.get<int64_t>();
    return i < 128 ? i + 100 : i - 100;
  }
  if (v.is_number_float()) {
    const double d = v.get<double>();
    return d == 0.0 ? 1.5 : 2.0 * d;
  }
  if (v.is_string()) return v.get<std::string>() + "_changed";
  ADD_FAILURE() << "unexpected leaf " << v;
  return v;
}

// Every leaf of to_json(base), changed on its own, is read back by from_json into its own member
// and written again unchanged (a member from_json skips, or reads into another member, fails
// here). Strings the library rejects are enum names (tested apart). Leaves under `skip`
// (pointer prefixes) are not changed.
template <typename T>
void ExpectEveryLeafRoundTrips(const T& base, const std::vector<std::string>& skip = {}) {
  const json j = base;
  size_t checked = 0;
  for (const json::json_pointer& leaf : Leaves(j)) {
    const std::string path = leaf.to_string();
    bool skipped = false;
    for (const auto& prefix : skip) skipped = skipped || path.rfind(prefix, 0) == 0;
    if (skipped) continue;
    json changed = j;
    changed[leaf] = Changed(j[leaf]);
    T y = base;
    try {
      changed.get_to(y);
    } catch (const std::invalid_argument& e) {  // OptionsJsonError, or libs/synth codec's own
      EXPECT_TRUE(j[leaf].is_string()) << path << ": " << e.what();
      continue;
    }
    EXPECT_EQ(json(y), changed) << path;
    ++checked;
  }
  EXPECT_GT(checked, 0u);
}

// Key paths ("a", "a.b") of a JSON object, objects expanded down to `depth` levels.
std::set<std::string> KeyPaths(const json& j, int depth, const std::string& prefix = "") {
  std::set<std::string> keys;
  for (const auto& [key, value] : j.items()) {
    const std::string path = prefix.empty() ? key : prefix + "." + key;
    if (value.is_object() && depth > 1) {
      const auto sub = KeyPaths(value, depth - 1, path);
      keys.insert(sub.begin(), sub.end());
    } else {
      keys.insert(path);
    }
  }
  return keys;
}

std::set<std::string> KeysOf(const json& j) { return KeyPaths(j, 1); }

std::set<std::string> YamlKeyPaths(const YAML::Node& node, const std::string& prefix = "") {
  std::set<std::string> keys;
  for (const auto& kv : node) {
    const std::string path = prefix.empty() ? kv.first.as<std::string>() : prefix + "." + kv.first.as<std::string>();
    if (kv.second.IsMap()) {
      const auto sub = YamlKeyPaths(kv.second, path);
      keys.insert(sub.begin(), sub.end());
    } else {
      keys.insert(path);
    }
  }
  return keys;
}

// A YAML value as JSON of the type `like` has (what the --config loader does with its schema).
json YamlAs(const YAML::Node& n, const json& like) {
  if (like.is_boolean()) return n.as<bool>();
  if (like.is_number_unsigned()) return n.as<uint64_t>();
  if (like.is_number_integer()) return n.as<int64_t>();
  if (like.is_number_float()) return n.as<double>();
  if (like.is_string()) return n.as<std::string>();
  if (like.is_array()) {
    json a = json::array();
    for (const auto& e : n) a.push_back(like.empty() ? json(e.as<double>()) : YamlAs(e, like.front()));
    return a;
  }
  ADD_FAILURE() << "unexpected schema value " << like;
  return nullptr;
}

// Sets the YAML mapping's values into `j` (every key must exist there).
void MergeYaml(const YAML::Node& node, json* j) {
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    ASSERT_TRUE(j->contains(key)) << key;
    if (kv.second.IsMap())
      MergeYaml(kv.second, &(*j)[key]);
    else
      (*j)[key] = YamlAs(kv.second, (*j)[key]);
  }
}

// The accepted names are in the error of an unknown enum name.
template <typename T>
void ExpectUnknownName(json j, const json::json_pointer& at, const std::string& accepted) {
  j[at] = "no_such_name";
  T y;
  try {
    j.get_to(y);
    ADD_FAILURE() << at.to_string() << ": no error for an unknown name";
  } catch (const std::invalid_argument& e) {  // OptionsJsonError, or libs/synth codec's own
    EXPECT_NE(std::string(e.what()).find("no_such_name"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(accepted), std::string::npos) << e.what();
  }
  j[at] = 3;  // a number instead of a name
  EXPECT_THROW(j.get_to(y), std::invalid_argument) << at.to_string();
}

json::json_pointer Ptr(const std::string& s) { return json::json_pointer(s); }

// ---------------------------------------------------------------------------------------------
// Non-default options of every tool (nested options and enums included).

LabelSet SmallLabelSet() {
  LabelSet set;
  EXPECT_TRUE(set.Add({0, "unknown", {0, 0, 0}}).ok());
  EXPECT_TRUE(set.Add({7, "bed", {200, 10, 255}}).ok());
  return set;
}

mapping::FuseTsdfOptions ChangedFuseTsdf() {
  mapping::FuseTsdfOptions o;
  o.dataset = "/data/tum/fr1_desk";
  o.trajectory = "est.txt";
  o.labels_dir = "seg";
  o.out_dir = "out";
  o.label_source = mapping::LabelSource::kTopk;
  o.skip_classes = {"person", "chair"};
  o.voxel_size_m = 0.01;
  o.integrator.type = mapping::IntegratorType::kFast;
  o.integrator.weighting = mapping::WeightingMode::kInverseSquareDepth;
  o.integrator.skip_classes = {14, 3};
  o.integrator.max_weight = 123.25f;
  o.semantic.measurement_probability = 0.75f;
  o.mesher.color_mode = mapping::MeshColorMode::kConfidence;
  o.mesher.label_set = SmallLabelSet();
  o.max_frames = 40;
  o.keyframe_min_rotation_deg = 2.5;
  o.progress = SilentProgress();  // not serialised
  return o;
}

segmentation::SegmentRunOptions ChangedSegment() {
  segmentation::SegmentRunOptions o;
  o.dataset = "/data/replica/room0";
  o.model_config = "configs/models/espnetv2_voc.yaml";
  o.out = "seg";
  o.indoor = true;
  o.gravity = "planes";
  o.topk = 3;
  o.backend.threads = 2;
  o.backend.fast_path = false;
  o.structure.max_walls = 4;
  o.structure.seed = 99;
  o.merge.structure_confidence = 0.6f;
  o.instances.min_pixels = 12;
  o.temporal.decay = 0.5f;
  o.crf.alpha = 0.25;
  return o;
}

vio::VioRunOptions ChangedVio() {
  vio::VioRunOptions o;
  o.dataset = "/data/7scenes/chess";
  o.out_dir = "vio";
  o.labels_dir = "seg";
  o.dynamic_classes = {14, 5};
  o.seed = 7;
  o.max_frames = 100;
  o.pose_frame = "depth";
  o.color_from_depth = Rigid3d(Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5), Eigen::Vector3d(0.025, -0.001, 0.002));
  o.odometry.tracker.detector = vio::DetectorType::kOrb;
  o.odometry.tracker.max_features = 150;
  o.odometry.tracker.rotation_prior = false;
  o.odometry.tracker.rotation_prior_width_px = 64;
  o.odometry.depth.edge_rel = 0.05;
  o.odometry.pose.min_inliers = 20;
  o.odometry.window.window_size = 9;
  o.odometry.window.depth_noise.sigma0_m = 0.002;
  o.odometry.window.depth_noise.z0_m = 0.5;
  o.odometry.pose.depth_noise = o.odometry.window.depth_noise;  // one depth_noise for both
  o.odometry.keyframe.compensate_rotation = true;
  o.odometry.keyframe_fallback.enabled = false;
  o.odometry.keyframe_fallback.match_ratio = 0.75;
  o.odometry.min_init_features = 40;
  o.odometry.seed = 7;
  return o;
}

eval::EvalAteOptions ChangedEvalAte() {
  eval::EvalAteOptions o;
  o.gt_path = "gt.txt";
  o.est_paths = {"a.txt", "b.txt"};
  o.est_names = {"a", "b"};
  o.run_paths = {"run1.txt"};
  o.duplicate_stamps = "error";
  o.out_dir = "eval";
  o.table_formats = {"md"};
  o.write_plots = false;
  o.runs.success_threshold_m = 0.1;
  auto& ev = o.evaluation;
  ev.association.arithmetic = eval::StampArithmetic::kExactNs;
  ev.association.t_start_s = 1.5;
  ev.association.max_diff_s = 0.01;
  ev.alignment.method = eval::AlignmentMethod::kPosYaw;
  ev.alignment.align_t_end_s = 10.0;
  ev.alignment.n_to_align = 50;
  ev.rpe.unit = eval::DeltaUnit::kMetres;
  ev.rpe.delta = 0.5;
  ev.compute_kitti = false;
  ev.kitti.lengths_m = {50, 100};
  ev.relative.percentages = {25, 50};
  ev.completion_max_gap_s = 0.3;
  return o;
}

eval::EvalCompletenessOptions ChangedEvalCompleteness() {
  eval::EvalCompletenessOptions o;
  o.rec_path = "mesh.ply";
  o.gt_path = "gt.ply";
  o.out_dir = "eval";
  o.table_formats = {"json"};
  o.observed_dilation = 2;
  auto& e = o.eval;
  e.rec_mode = eval::SurfaceMode::kCloud;
  e.semantic = eval::SemanticMode::kOff;
  e.sampling.seed = 5;
  e.gt_from_rec(0, 3) = 1.25;
  e.gt_from_rec(1, 1) = -1.0;
  e.icp_enabled = true;
  e.icp.max_iterations = 7;
  e.thresholds_m = {0.03};
  e.ignore_label = -1;
  eval::LabelMapping map;
  map.table = {{1, 15}, {5, 4}};
  e.rec_label_map = map;
  e.observed_mask = eval::VoxelMask(0.1);  // not serialised
  return o;
}

synth::SynthOptions ChangedSynth() {
  synth::SynthOptions o;
  o.out_dir = "synth";
  o.scene = synth::SceneKind::kTerrain;
  o.trajectory = "survey_oblique";
  o.frames = 60;
  o.width = 320;
  o.distortion_model = "radtan";
  o.distortion = {0.1, -0.05, 0.001, 0.002};
  o.imu.densities.gyro_random_walk = 1e-4;
  o.imu.noise = false;
  o.depth_noise.enabled = true;
  o.depth_noise.max_range_m = 4.0;
  o.color_noise.sigma = 3.0;
  o.motion_blur = true;
  o.blur_samples = 3;
  o.fast_rotation_rate_rad_s = 1.5;
  o.indoor.windows = 3;
  o.terrain.trees = 10;
  o.geo_reference = true;
  o.origin_lat_deg = -33.9;
  return o;
}

// ---------------------------------------------------------------------------------------------
// Round trips

TEST(OptionsJson, FuseTsdfRoundTrips) {
  ExpectRoundTrip(mapping::FuseTsdfOptions{});
  const auto changed = ChangedFuseTsdf();
  ExpectRoundTrip(changed);
  EXPECT_NE(json(changed), json(mapping::FuseTsdfOptions{}));
  mapping::FuseTsdfOptions back;
  json(changed).get_to(back);
  EXPECT_EQ(back.integrator.type, mapping::IntegratorType::kFast);
  EXPECT_EQ(back.integrator.skip_classes, (std::vector<uint16_t>{14, 3}));
  EXPECT_EQ(back.semantic.measurement_probability, 0.75f);
  EXPECT_EQ(back.mesher.label_set.size(), 2u);
  EXPECT_EQ(back.label_source, mapping::LabelSource::kTopk);
  const json j = changed;
  EXPECT_EQ(j.at("integrator").at("type"), "fast");
  EXPECT_EQ(j.at("mesher").at("color_mode"), "confidence");
  EXPECT_EQ(j.at("mesher").at("label_set").at(1), json({{"id", 7}, {"name", "bed"}, {"rgb", {200, 10, 255}}}));
  EXPECT_FALSE(j.contains("progress"));
  ExpectEveryLeafRoundTrips(mapping::FuseTsdfOptions{});
  ExpectEveryLeafRoundTrips(changed);
}

TEST(OptionsJson, SegmentRoundTrips) {
  ExpectRoundTrip(segmentation::SegmentRunOptions{});
  const auto changed = ChangedSegment();
  ExpectRoundTrip(changed);
  EXPECT_NE(json(changed), json(segmentation::SegmentRunOptions{}));
  segmentation::SegmentRunOptions back;
  json(changed).get_to(back);
  EXPECT_EQ(back.structure.seed, 99u);
  EXPECT_FALSE(back.backend.fast_path);
  EXPECT_EQ(back.crf.alpha, 0.25);
  EXPECT_EQ(json(changed).at("backend"), json({{"threads", 2}, {"fast_path", false}}));
  ExpectEveryLeafRoundTrips(segmentation::SegmentRunOptions{});
  ExpectEveryLeafRoundTrips(changed);
}

TEST(OptionsJson, VioRoundTrips) {
  ExpectRoundTrip(vio::VioRunOptions{});
  const auto changed = ChangedVio();
  ExpectRoundTrip(changed);
  EXPECT_NE(json(changed), json(vio::VioRunOptions{}));
  vio::VioRunOptions back;
  json(changed).get_to(back);
  EXPECT_EQ(back.odometry.tracker.detector, vio::DetectorType::kOrb);
  EXPECT_EQ(back.odometry.window.window_size, 9);
  EXPECT_FALSE(back.odometry.keyframe_fallback.enabled);
  EXPECT_EQ(back.odometry.keyframe_fallback.match_ratio, 0.75);
  EXPECT_EQ(back.odometry.pose.depth_noise.sigma0_m, 0.002);  // the shared section reaches both
  EXPECT_EQ(back.odometry.window.depth_noise.z0_m, 0.5);
  EXPECT_EQ(back.dynamic_classes, (std::vector<int>{14, 5}));
  EXPECT_TRUE(back.color_from_depth.rotation.coeffs() == changed.color_from_depth.rotation.coeffs());
  EXPECT_TRUE(back.color_from_depth.translation == changed.color_from_depth.translation);
  // The rotation is not re-normalized on its own (exact round trip); it is unit within rounding.
  ExpectEveryLeafRoundTrips(vio::VioRunOptions{}, {"/color_from_depth/rotation_xyzw"});
  ExpectEveryLeafRoundTrips(changed, {"/color_from_depth/rotation_xyzw"});
}

TEST(OptionsJson, VioColorFromDepthRotationIsNormalized) {
  json j = vio::VioRunOptions{};
  j["color_from_depth"]["rotation_xyzw"] = {0.0, 0.0, 0.0, 2.0};
  vio::VioRunOptions o;
  j.get_to(o);
  EXPECT_EQ(o.color_from_depth.rotation.w(), 1.0);
  j["color_from_depth"]["rotation_xyzw"] = {0.0, 0.0, 0.0, 0.0};
  EXPECT_THROW(j.get_to(o), OptionsJsonError);
  j = vio::VioRunOptions{};
  j["pose"]["depth_noise"] = j["depth_noise"];  // only the shared section
  EXPECT_THROW(j.get_to(o), OptionsJsonError);
}

TEST(OptionsJson, EvalAteRoundTrips) {
  ExpectRoundTrip(eval::EvalAteOptions{});
  const auto changed = ChangedEvalAte();
  ExpectRoundTrip(changed);
  EXPECT_NE(json(changed), json(eval::EvalAteOptions{}));
  eval::EvalAteOptions back;
  json(changed).get_to(back);
  EXPECT_EQ(back.evaluation.alignment.method, eval::AlignmentMethod::kPosYaw);
  EXPECT_EQ(back.evaluation.association.t_start_s, std::optional<double>(1.5));
  EXPECT_FALSE(back.evaluation.association.t_end_s.has_value());
  EXPECT_EQ(back.evaluation.rpe.unit, eval::DeltaUnit::kMetres);
  EXPECT_EQ(back.est_paths.size(), 2u);
  const json j = changed;
  EXPECT_TRUE(j.at("evaluation").at("association").at("t_end_s").is_null());
  EXPECT_EQ(j.at("evaluation").at("rpe").at("unit"), "m");
  EXPECT_EQ(j.at("evaluation").at("association").at("arithmetic"), "exact");
  ExpectEveryLeafRoundTrips(eval::EvalAteOptions{});
  ExpectEveryLeafRoundTrips(changed);
}

TEST(OptionsJson, CompareRoundTrips) {
  ExpectRoundTrip(eval::CompareOptions{});
  eval::CompareOptions c;
  c.result_paths = {"a/results.json", "b"};
  c.out_dir = "cmp";
  c.table_formats = {"csv", "tex"};
  ExpectRoundTrip(c);
  EXPECT_EQ(KeysOf(json(c)),
            (std::set<std::string>{"result_paths", "out_dir", "table_formats", "baseline", "max_regression_pct"}));
  ExpectEveryLeafRoundTrips(c);
}

TEST(OptionsJson, EvalCompletenessRoundTrips) {
  ExpectRoundTrip(eval::EvalCompletenessOptions{});
  const auto changed = ChangedEvalCompleteness();
  ExpectRoundTrip(changed);
  EXPECT_NE(json(changed), json(eval::EvalCompletenessOptions{}));
  eval::EvalCompletenessOptions back;
  json(changed).get_to(back);
  EXPECT_EQ(back.eval.semantic, eval::SemanticMode::kOff);
  EXPECT_EQ(back.eval.rec_mode, eval::SurfaceMode::kCloud);
  EXPECT_TRUE(back.eval.gt_from_rec == changed.eval.gt_from_rec);
  ASSERT_TRUE(back.eval.rec_label_map.has_value());
  EXPECT_EQ(back.eval.rec_label_map->table, changed.eval.rec_label_map->table);
  EXPECT_FALSE(back.eval.gt_label_map.has_value());
  const json j = changed;
  EXPECT_EQ(j.at("eval").at("gt_from_rec").at(0), json({1.0, 0.0, 0.0, 1.25}));
  EXPECT_EQ(j.at("eval").at("semantic"), "off");
  EXPECT_FALSE(j.at("eval").contains("observed_mask"));
  ExpectEveryLeafRoundTrips(eval::EvalCompletenessOptions{});
  // (A changed source id of a label mapping re-sorts the table: checked above.)
  ExpectEveryLeafRoundTrips(changed, {"/eval/rec_label_map/table"});
}

TEST(OptionsJson, EvalObjectsRoundTrips) {
  eval::EvalObjectsOptions o;
  ExpectRoundTrip(o);
  o.est_path = "map/objects.json";
  o.dataset = "seq";
  o.detection.iou_thresholds = {0.3};
  o.detection.classes = {"chair", "table"};
  o.tracking.class_aware = false;
  o.table_formats = {"md"};
  ExpectRoundTrip(o);
  ExpectEveryLeafRoundTrips(eval::EvalObjectsOptions{});
  ExpectEveryLeafRoundTrips(o);
}

TEST(OptionsJson, DatasetRoundTrips) {
  ExpectRoundTrip(datasets::SummaryOptions{});
  ExpectRoundTrip(datasets::OpenOptions{});
  const datasets::ConvertOptions defaults;
  ExpectRoundTrip(defaults);
  datasets::ConvertOptions c;
  c.input = "in";
  c.output = "out";
  c.overwrite = true;
  c.open.layout = "tum";
  c.open.time_offset_s = -0.25;
  c.open.fail_on_error_diagnostics = false;
  ExpectRoundTrip(c);
  datasets::ConvertOptions back;
  json(c).get_to(back);
  EXPECT_EQ(back.open.time_offset_s, -0.25);
  EXPECT_EQ(KeysOf(json(c)), (std::set<std::string>{"input", "output", "to", "open", "overwrite", "first_frame",
                                                    "stride", "max_frames"}));
  datasets::SummaryOptions s;
  s.depth_samples = 12;
  ExpectRoundTrip(s);
  EXPECT_EQ(json(s), json({{"depth_samples", 12}}));
  ExpectEveryLeafRoundTrips(datasets::SummaryOptions{});
  ExpectEveryLeafRoundTrips(datasets::OpenOptions{});
  ExpectEveryLeafRoundTrips(c);
}

TEST(OptionsJson, SynthRoundTrips) {
  ExpectRoundTrip(synth::SynthOptions{});
  const auto changed = ChangedSynth();
  ExpectRoundTrip(changed);
  EXPECT_NE(json(changed), json(synth::SynthOptions{}));
  synth::SynthOptions back;
  json(changed).get_to(back);
  EXPECT_EQ(back.scene, synth::SceneKind::kTerrain);
  EXPECT_EQ(back.imu.densities.gyro_random_walk, 1e-4);
  EXPECT_EQ(back.blur_samples, 3);
  EXPECT_EQ(back.origin_lat_deg, -33.9);
  ExpectEveryLeafRoundTrips(synth::SynthOptions{});
  ExpectEveryLeafRoundTrips(changed);
}

// ---------------------------------------------------------------------------------------------
// Enums

TEST(OptionsJson, UnknownEnumNamesNameTheAcceptedOnes) {
  const json fuse = mapping::FuseTsdfOptions{};
  ExpectUnknownName<mapping::FuseTsdfOptions>(fuse, Ptr("/label_source"), "auto, argmax or topk");
  ExpectUnknownName<mapping::FuseTsdfOptions>(fuse, Ptr("/integrator/type"), "simple, merged, fast or projective");
  ExpectUnknownName<mapping::FuseTsdfOptions>(fuse, Ptr("/integrator/weighting"), "constant or inverse_square_depth");
  ExpectUnknownName<mapping::FuseTsdfOptions>(fuse, Ptr("/mesher/color_mode"), "rgb, semantic or confidence");
  ExpectUnknownName<vio::VioRunOptions>(vio::VioRunOptions{}, Ptr("/tracker/detector"), "fast, shi_tomasi or orb");
  const json ate = eval::EvalAteOptions{};
  ExpectUnknownName<eval::EvalAteOptions>(ate, Ptr("/evaluation/association/arithmetic"), "tum or exact");
  ExpectUnknownName<eval::EvalAteOptions>(ate, Ptr("/evaluation/alignment/method"),
                                          "none, se3, sim3, scale, posyaw or origin");
  ExpectUnknownName<eval::EvalAteOptions>(ate, Ptr("/evaluation/rpe/unit"), "f, m, s or rad");
  const json completeness = eval::EvalCompletenessOptions{};
  ExpectUnknownName<eval::EvalCompletenessOptions>(completeness, Ptr("/eval/rec_mode"), "auto, mesh or cloud");
  ExpectUnknownName<eval::EvalCompletenessOptions>(completeness, Ptr("/eval/semantic"), "auto, on or off");
  ExpectUnknownName<synth::SynthOptions>(synth::SynthOptions{}, Ptr("/scene"), "indoor or terrain");
}

TEST(OptionsJson, EnumsAreWrittenByName) {
  for (auto m : {eval::SemanticMode::kAuto, eval::SemanticMode::kOn, eval::SemanticMode::kOff}) {
    const json j = m;
    ASSERT_TRUE(j.is_string());
    EXPECT_EQ(j.get<eval::SemanticMode>(), m);
  }
  EXPECT_EQ(json(eval::SemanticMode::kOn), "on");
  EXPECT_EQ(json(mapping::LabelSource::kArgmax), "argmax");
  EXPECT_EQ(json(vio::DetectorType::kShiTomasi), "shi_tomasi");
  EXPECT_EQ(json(eval::AlignmentMethod::kSim3), "sim3");
  EXPECT_EQ(json(synth::SceneKind::kTerrain), "terrain");
}

TEST(OptionsJson, LabelSetRejectsDuplicates) {
  json j = SmallLabelSet();
  j.push_back({{"id", 7}, {"name", "bed2"}, {"rgb", {1, 2, 3}}});
  LabelSet set;
  EXPECT_THROW(j.get_to(set), OptionsJsonError);
  EXPECT_THROW(json({{"id", 1}}).get_to(set), OptionsJsonError);  // not an array
}

TEST(OptionsJson, MissingKeysAreErrors) {
  json j = mapping::FuseTsdfOptions{};
  j["integrator"].erase("max_weight");
  mapping::FuseTsdfOptions o;
  EXPECT_THROW(j.get_to(o), json::out_of_range);
  json v = vio::VioRunOptions{};
  v.erase("depth_noise");
  vio::VioRunOptions vo;
  EXPECT_THROW(v.get_to(vo), json::out_of_range);
}

// ---------------------------------------------------------------------------------------------
// vio: the configs/vio/default.yaml layout

TEST(OptionsJson, VioKeysAreDefaultYamlKeysPlusTheListedOnes) {
  const YAML::Node yaml = YAML::LoadFile((testing::SourceDir() / "configs/vio/default.yaml").string());
  const std::set<std::string> yaml_keys = YamlKeyPaths(yaml);
  const json defaults = vio::VioRunOptions{};
  const std::set<std::string> json_keys = KeyPaths(defaults, 2);
  for (const auto& k : yaml_keys) EXPECT_TRUE(json_keys.count(k)) << "default.yaml key not in to_json: " << k;
  // What to_json has beyond default.yaml (the keys default.yaml leaves at their defaults, and the
  // inputs / outputs).
  const std::set<std::string> extra = {"dataset",
                                       "out_dir",
                                       "layout",
                                       "labels_dir",
                                       "dynamic_classes",
                                       "color_from_depth.translation",
                                       "color_from_depth.rotation_xyzw",
                                       "min_init_features",
                                       "odometry_seed",
                                       "tracker.shi_tomasi_quality",
                                       "tracker.border_px",
                                       "depth.min_valid_fraction",
                                       "pose.depth_inlier_sigmas",
                                       "pose.ransac_confidence",
                                       "pose.refine_iterations",
                                       "pose.huber_sigmas",
                                       "pose.use_depth",
                                       "window.reprojection_sigma_px",
                                       "window.use_depth_residuals",
                                       "window.outlier_threshold_px",
                                       "keyframe.parallax_focal_px"};
  std::set<std::string> expected = yaml_keys;
  expected.insert(extra.begin(), extra.end());
  EXPECT_EQ(json_keys, expected);
  // default.yaml documents the defaults: loading it changes nothing.
  json merged = defaults;
  MergeYaml(yaml, &merged);
  EXPECT_EQ(merged, defaults);
}

// ---------------------------------------------------------------------------------------------
// synth: the SynthOptionsJson layout (semslam_synth.json "options")

void ExpectContainsSynthOptionsJson(const synth::SynthOptions& o) {
  const json theirs = json::parse(synth::SynthOptionsJson(o));
  const json mine = o;
  const auto theirs_flat = theirs.flatten();
  const auto mine_flat = mine.flatten();
  for (const auto& [pointer, value] : theirs_flat.items()) {
    ASSERT_TRUE(mine_flat.contains(pointer)) << pointer;
    EXPECT_EQ(mine_flat.at(pointer), value) << pointer;
  }
  std::set<std::string> extra;
  for (const auto& k : KeysOf(mine))
    if (!theirs.contains(k)) extra.insert(k);
  std::set<std::string> expected_extra = {"out_dir"};
  if (!o.geo_reference) expected_extra.insert("origin");
  EXPECT_EQ(extra, expected_extra);
  EXPECT_EQ(KeyPaths(mine, 2).size(), KeyPaths(theirs, 2).size() + (o.geo_reference ? 1 : 4));
}

TEST(OptionsJson, SynthHasEverySynthOptionsJsonKey) {
  ExpectContainsSynthOptionsJson(synth::SynthOptions{});
  ExpectContainsSynthOptionsJson(ChangedSynth());
}

// ---------------------------------------------------------------------------------------------
// Summaries: the keys run.json "results" shows today

TEST(SummaryJson, Timing) {
  TimingSummary t;
  t.count = 3;
  t.min_ms = 1.5;
  t.median_ms = 2.0;
  EXPECT_EQ(KeysOf(json(t)),
            (std::set<std::string>{"count", "total_ms", "mean_ms", "median_ms", "p95_ms", "min_ms", "max_ms"}));
  EXPECT_EQ(json(t).at("min_ms"), 1.5);
  const json stages = pipeline::StageTimingsToJson({{"read", t}, {"integrate", TimingSummary{}}});
  EXPECT_EQ(KeysOf(stages), (std::set<std::string>{"read", "integrate"}));
  EXPECT_EQ(stages.at("read"), json(t));
  EXPECT_EQ(pipeline::StageTimingsToJson({"read", "integrate"}, {t, TimingSummary{}}), stages);
}

TEST(SummaryJson, FuseTsdf) {
  mapping::FuseTsdfSummary s;
  s.frames_fused = 12;
  s.map_bytes = 3 * 1024 * 1024;
  s.mesh_min = Eigen::Vector3f(-1.0f, -2.0f, 0.0f);
  s.outputs = {"out/mesh.ply", "out/labels.csv"};
  s.warnings = {"w"};
  s.timings = {{"read", TimingSummary{}}};
  const json j = s;
  EXPECT_EQ(KeysOf(j), (std::set<std::string>{"frames_selected", "frames_fused", "frames_unposed", "valid_pixels",
                                               "skipped_pixels", "semantic", "label_source", "topk", "num_classes",
                                               "blocks", "observed_voxels", "map_mb", "mesh_vertices", "mesh_faces", "mesh_faces_extracted",
                                               "mesh_min", "mesh_max", "truncation_m", "outputs", "warnings",
                                               "frames_without_labels", "instances"}));
  EXPECT_EQ(j.at("map_mb"), 3.0);
  EXPECT_EQ(j.at("frames_fused"), 12);
  EXPECT_EQ(j.at("mesh_min"), json({-1.0, -2.0, 0.0}));
  EXPECT_EQ(j.at("outputs"), json({"out/mesh.ply", "out/labels.csv"}));
}

TEST(SummaryJson, SegmentKeysAreRunJsonResults) {
  segmentation::SegmentRunSummary s;
  s.model_name = "espnetv2";
  s.task = "segmentation";
  s.source = "images";
  s.frames = 4;
  s.warnings = {"a"};
  EXPECT_EQ(KeysOf(json(s)), (std::set<std::string>{"model", "task", "source", "frames", "warnings"}));
  s.task = "detection";
  s.detections = 9;
  s.gravity_source = "planes x4";
  EXPECT_EQ(KeysOf(json(s)), (std::set<std::string>{"model", "task", "source", "frames", "detections",
                                                     "gravity_source", "warnings"}));
}

TEST(SummaryJson, VioKeysAreRunJsonResults) {
  vio::VioSummary s;
  s.frames = 100;
  s.keyframes = 20;
  s.gaps = {{3, 5}, {40, 41}};
  s.depth_handling = "register";
  s.pose_frame = "depth";
  s.layout = "7scenes";
  s.frontend.count = 100;
  s.frontend.min_ms = 0.5;
  s.frontend.median_ms = 2.25;
  s.total.p95_ms = 9.0;
  s.mean_features = 250.5;
  const json j = s;
  EXPECT_EQ(KeysOf(j), (std::set<std::string>{"frames", "keyframes", "tracked_frames", "lost_frames",
                                              "reinitializations", "relocalizations", "gaps", "depth_registered", "depth_handling",
                                              "pose_frame", "depth_noise_model", "layout", "frontend_ms",
                                              "tracking_ms", "backend_ms", "total_ms", "mean_features",
                                              "mean_inliers", "frames_with_mask", "inertial_frames",
                                              "recovered_frames", "imu_used", "imu_initialization", "loop_closure"}));
  EXPECT_EQ(KeysOf(j.at("loop_closure")),
            (std::set<std::string>{"enabled", "vocabulary", "vocabulary_words", "vocabulary_load_ms", "queries",
                                   "candidates", "verified", "accepted", "rejected", "features_ms_per_keyframe",
                                   "query_ms_per_keyframe", "verify_ms_total", "pose_graph_ms",
                                   "pose_graph_iterations", "pose_graph_dof"}));
  EXPECT_EQ(KeysOf(j.at("imu_initialization")),
            (std::set<std::string>{"initialized", "attempts", "frame_index", "time_s", "last_failure", "gravity_world",
                                   "gyro_bias", "rotation_deg", "accel_std_m_s2", "unconstrained_gravity_m_s2"}));
  EXPECT_EQ(KeysOf(j.at("frontend_ms")),
            (std::set<std::string>{"count", "mean_ms", "median_ms", "p95_ms", "max_ms", "total_ms"}));
}

TEST(SummaryJson, EvalAte) {
  eval::EvalAteSummary s;
  eval::TrajectoryEvaluation e;
  e.name = "orb";
  e.matches.gt.resize(5);
  e.ate.translation_m.rmse = 0.0125;
  e.alignment.gt_from_est.scale = 1.5;
  s.estimates.push_back(e);
  e.name = "vio";
  e.matches.gt.resize(3);
  s.estimates.push_back(e);
  s.gt_poses = 10;
  const json j = s;
  EXPECT_EQ(KeysOf(j), (std::set<std::string>{"orb", "vio"}));
  EXPECT_EQ(j.at("orb"), json({{"ate_rmse_m", 0.0125}, {"pairs", 5}, {"scale", 1.5}}));
  EXPECT_EQ(j.at("vio").at("pairs"), 3);
  eval::CompareSummary c;
  c.rows = 4;
  EXPECT_EQ(json(c), json({{"rows", 4}}));
}

TEST(SummaryJson, EvalCompletenessIsMetricsJson) {
  eval::EvalCompletenessSummary s;
  EXPECT_EQ(json(s), json::object());
  s.metrics_json = eval::MetricsToJson(s.result, IndoorLabelSet());
  const json j = s;
  EXPECT_EQ(j, json::parse(s.metrics_json));
  for (const char* key : {"accuracy", "completeness", "tanks_and_temples", "eth3d", "dtu", "scannet_atlas"})
    EXPECT_TRUE(j.contains(key)) << key;
}

TEST(SummaryJson, DatasetIsDatasetsSummaryToJson) {
  datasets::DatasetSummary s;
  s.layout = "tum";
  s.root = "/data/tum";
  s.frames = 30;
  s.first_stamp_ns = 1305031102175304000;
  s.last_stamp_ns = 1305031103175304000;
  s.camera = Camera::Pinhole(640, 480, 525, 525, 319.5, 239.5);
  s.has_depth = true;
  s.imu_from_cam = Rigid3d(Eigen::Quaterniond(0.5, 0.5, 0.5, 0.5), Eigen::Vector3d(0.1, 0.0, -0.2));
  s.diagnostics = {{datasets::Severity::kWarning, "gt_partial_coverage", "GT covers 40% of the frames"}};
  const json without_gravity = s;
  EXPECT_EQ(without_gravity, json::parse(datasets::SummaryToJson(s)));
  s.gravity_world = Eigen::Vector3d(0, 0, -9.81);
  const json j = s;
  EXPECT_EQ(j, json::parse(datasets::SummaryToJson(s)));
  EXPECT_EQ(KeysOf(j), (std::set<std::string>{"layout", "root", "frames", "first_stamp_s", "last_stamp_s",
                                              "duration_s", "rate_hz", "resolution", "camera", "depth", "imu",
                                              "gravity_world", "ground_truth", "diagnostics"}));
  datasets::ConvertSummary c;
  c.frames = 8;
  c.depth_pixels_clipped = 2;
  EXPECT_EQ(json(c), json({{"frames", 8}, {"gt_poses", 0}, {"imu_samples", 0}, {"depth_pixels_clipped", 2}}));
}

TEST(SummaryJson, Synth) {
  synth::SynthSummary s;
  s.frames = 60;
  s.classes = {"floor", "wall"};
  s.scene = "indoor";
  s.path_length_m = 3.5;
  const json j = s;
  EXPECT_EQ(KeysOf(j), (std::set<std::string>{"frames", "imu_samples", "triangles", "objects", "classes", "scene",
                                              "trajectory", "duration_s", "path_length_m"}));
  EXPECT_EQ(j.at("classes"), json({"floor", "wall"}));
  EXPECT_EQ(j.at("path_length_m"), 3.5);
}

}  // namespace
}  // namespace semslam
