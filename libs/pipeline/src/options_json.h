// One to/from-JSON definition per Options / Summary struct of the tools (private to libs/pipeline).
// Conventions in json_util.h. Each declaration is in the struct's own namespace (ADL), so
// `nlohmann::json j = options;` and `j.get<mapping::FuseTsdfOptions>()` work anywhere in the layer.
//
// Options: to_json + from_json; from_json(to_json(x)) reproduces x exactly. Every data member is
// a key named like the C++ member (nested Options structs as nested objects, enums by name);
// callbacks (progress, loaders) and run-time data structures are skipped, as each definition
// says. Two layouts are kept for compatibility instead: vio::VioRunOptions (the sections of
// configs/vio/default.yaml) and synth::SynthOptions (libs/synth's own codec,
// synth/synth_options_json.h: semslam_synth.json's "options" plus out_dir). from_json needs
// every key to_json writes (the --config loader merges a file onto the JSON of the current
// options first); it throws nlohmann::json::exception
// for a missing key or a value of the wrong JSON type and std::invalid_argument for a value the
// library rejects (pipeline::OptionsJsonError, or libs/synth's codec's own: an unknown enum name,
// the message naming the accepted ones).
//
// Summaries: to_json only, with the keys run.json "results" (or the library's own *ToJson) show
// today; each definition lists the members run.json carries elsewhere (inputs, timings).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "json_util.h"
#include "semslam/core/label_set.h"
#include "semslam/core/timer.h"
#include "semslam/datasets/dataset_ops.h"
#include "semslam/datasets/frame_source.h"
#include "semslam/eval/alignment.h"
#include "semslam/eval/association.h"
#include "semslam/eval/object_eval.h"
#include "semslam/eval/reconstruction_align.h"
#include "semslam/eval/reconstruction_eval.h"
#include "semslam/eval/reconstruction_metrics.h"
#include "semslam/eval/reconstruction_sampling.h"
#include "semslam/eval/trajectory_metrics.h"
#include "semslam/eval/trajectory_report.h"
#include "semslam/mapping/fuse_tsdf.h"
#include "semslam/mapping/integrator.h"
#include "semslam/mapping/mesher.h"
#include "semslam/mapping/semantic.h"
#include "semslam/mvs/mvs_depth.h"
#include "semslam/segmentation/indoor_merge.h"
#include "semslam/segmentation/model.h"
#include "semslam/segmentation/refinement.h"
#include "semslam/segmentation/segment_run.h"
#include "semslam/segmentation/structure_labeller.h"
#include "semslam/synth/imu_synth.h"
#include "semslam/synth/indoor_scene.h"
#include "semslam/synth/sensor_noise.h"
#include "semslam/synth/synth.h"
#include "semslam/synth/synth_options_json.h"
#include "semslam/synth/terrain_scene.h"
#include "semslam/vio/feature_depth.h"
#include "semslam/vio/feature_tracker.h"
#include "semslam/vio/odometry.h"
#include "semslam/vio/pose_estimator.h"
#include "semslam/vio/sliding_window.h"
#include "semslam/vio/vio_run.h"

// Declares to_json + from_json of an Options struct.
#define SEMSLAM_JSON_DECLARE(Type)                  \
  void to_json(nlohmann::json& j, const Type& o);   \
  void from_json(const nlohmann::json& j, Type& o)

// Defines (in a .cc, for a struct declared with SEMSLAM_JSON_DECLARE) the pair
// NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE would define inline: every listed member under its own name,
// from_json requiring each key. Out of line so that the header stays declarations only and the
// functions are not `inline` in one translation unit and declared plainly in another.
#define SEMSLAM_JSON_DEFINE_FIELDS(Type, ...)                                                 \
  void to_json(nlohmann::json& nlohmann_json_j, const Type& nlohmann_json_t) {                \
    NLOHMANN_JSON_EXPAND(NLOHMANN_JSON_PASTE(NLOHMANN_JSON_TO, __VA_ARGS__))                  \
  }                                                                                           \
  void from_json(const nlohmann::json& nlohmann_json_j, Type& nlohmann_json_t) {              \
    NLOHMANN_JSON_EXPAND(NLOHMANN_JSON_PASTE(NLOHMANN_JSON_FROM, __VA_ARGS__))                \
  }

namespace semslam {

// Core types used by the options and summaries.
SEMSLAM_JSON_DECLARE(LabelInfo);  // {"id", "name", "rgb": [r, g, b]}
SEMSLAM_JSON_DECLARE(LabelSet);   // array of LabelInfo in set order; from_json fails on a duplicate
// {"count", "total_ms", "mean_ms", "median_ms", "p95_ms", "min_ms", "max_ms"}
void to_json(nlohmann::json& j, const TimingSummary& t);

}  // namespace semslam

namespace semslam::pipeline {

// Per-stage timings as one object keyed by stage ({"read": {TimingSummary}, ...}), the form
// fuse_tsdf's run.json "timings" has (FuseTsdfSummary::timings) ...
nlohmann::json StageTimingsToJson(const std::vector<std::pair<std::string, TimingSummary>>& timings);
// ... and the same from parallel lists (SegmentRunSummary::stages / timings).
nlohmann::json StageTimingsToJson(const std::vector<std::string>& stages, const std::vector<TimingSummary>& timings);

}  // namespace semslam::pipeline

namespace semslam::mapping {

SEMSLAM_JSON_ENUM(LabelSource, LabelSourceName, ParseLabelSource)
SEMSLAM_JSON_ENUM(IntegratorType, IntegratorTypeName, ParseIntegratorType)
SEMSLAM_JSON_ENUM(WeightingMode, WeightingModeName, ParseWeightingMode)
SEMSLAM_JSON_ENUM(MeshColorMode, MeshColorModeName, ParseMeshColorMode)

SEMSLAM_JSON_DECLARE(IntegratorOptions);
SEMSLAM_JSON_DECLARE(SemanticOptions);
SEMSLAM_JSON_DECLARE(MesherOptions);
SEMSLAM_JSON_DECLARE(FuseTsdfOptions);
void to_json(nlohmann::json& j, const FuseTsdfSummary& s);

}  // namespace semslam::mapping

namespace semslam::mvs {

SEMSLAM_JSON_DECLARE(ViewSelectionOptions);
SEMSLAM_JSON_DECLARE(PatchMatchOptions);
SEMSLAM_JSON_DECLARE(ConsistencyOptions);
SEMSLAM_JSON_DECLARE(PlaneRansacOptions);
SEMSLAM_JSON_DECLARE(SearchDomainOptions);
SEMSLAM_JSON_DECLARE(FusionOptions);
SEMSLAM_JSON_DECLARE(MvsDepthOptions);
void to_json(nlohmann::json& j, const MvsDepthSummary& s);

}  // namespace semslam::mvs

namespace semslam::segmentation {

SEMSLAM_JSON_DECLARE(BackendOptions);
SEMSLAM_JSON_DECLARE(StructureOptions);
SEMSLAM_JSON_DECLARE(MergeOptions);
SEMSLAM_JSON_DECLARE(InstanceMaskOptions);
SEMSLAM_JSON_DECLARE(TemporalOptions);
SEMSLAM_JSON_DECLARE(ObjectCrfOptions);
SEMSLAM_JSON_DECLARE(SegmentRunOptions);
void to_json(nlohmann::json& j, const SegmentRunSummary& s);

}  // namespace semslam::segmentation

namespace semslam::vio {

SEMSLAM_JSON_ENUM(DetectorType, DetectorTypeName, ParseDetectorType)

SEMSLAM_JSON_DECLARE(FeatureTrackerOptions);
SEMSLAM_JSON_DECLARE(FeatureDepthOptions);
SEMSLAM_JSON_DECLARE(DepthNoiseModel);
SEMSLAM_JSON_DECLARE(PoseEstimatorOptions);
SEMSLAM_JSON_DECLARE(SlidingWindowOptions);
SEMSLAM_JSON_DECLARE(KeyframeOptions);
SEMSLAM_JSON_DECLARE(OdometryOptions);
SEMSLAM_JSON_DECLARE(OrbExtractionOptions);
SEMSLAM_JSON_DECLARE(PoseGraphOptions);
SEMSLAM_JSON_DECLARE(VioRunOptions);  // the configs/vio/default.yaml layout (see the definition)
void to_json(nlohmann::json& j, const VioSummary& s);

}  // namespace semslam::vio

namespace semslam::eval {

SEMSLAM_JSON_ENUM(StampArithmetic, StampArithmeticName, ParseStampArithmetic)
SEMSLAM_JSON_ENUM(AlignmentMethod, AlignmentMethodName, ParseAlignmentMethod)
SEMSLAM_JSON_ENUM(DeltaUnit, DeltaUnitName, ParseDeltaUnit)
SEMSLAM_JSON_ENUM(SurfaceMode, SurfaceModeName, ParseSurfaceMode)
// SemanticMode has no Name function in libs/eval: "auto", "on", "off" (defined in the .cc).
SEMSLAM_JSON_DECLARE(SemanticMode);

SEMSLAM_JSON_DECLARE(AssociationOptions);
SEMSLAM_JSON_DECLARE(AlignmentOptions);
SEMSLAM_JSON_DECLARE(RpeOptions);
SEMSLAM_JSON_DECLARE(KittiOptions);
SEMSLAM_JSON_DECLARE(RelativeErrorOptions);
SEMSLAM_JSON_DECLARE(TrajectoryEvaluationOptions);
SEMSLAM_JSON_DECLARE(RunsOptions);
SEMSLAM_JSON_DECLARE(EvalAteOptions);
SEMSLAM_JSON_DECLARE(CompareOptions);
void to_json(nlohmann::json& j, const EvalAteSummary& s);

SEMSLAM_JSON_DECLARE(SurfaceSamplingOptions);
SEMSLAM_JSON_DECLARE(IcpOptions);
SEMSLAM_JSON_DECLARE(LabelMapping);
SEMSLAM_JSON_DECLARE(ReconstructionEvalOptions);
SEMSLAM_JSON_DECLARE(EvalCompletenessOptions);
void to_json(nlohmann::json& j, const EvalCompletenessSummary& s);

// eval_objects (options_json_eval_objects.cc).
SEMSLAM_JSON_DECLARE(ObjectDetectionOptions);
SEMSLAM_JSON_DECLARE(TrackingOptions);
SEMSLAM_JSON_DECLARE(EvalObjectsOptions);
void to_json(nlohmann::json& j, const EvalObjectsSummary& s);

}  // namespace semslam::eval

namespace semslam::datasets {

SEMSLAM_JSON_DECLARE(SummaryOptions);
SEMSLAM_JSON_DECLARE(OpenOptions);
SEMSLAM_JSON_DECLARE(ConvertOptions);
void to_json(nlohmann::json& j, const DatasetSummary& s);
void to_json(nlohmann::json& j, const ConvertSummary& s);

}  // namespace semslam::datasets

namespace semslam::synth {

SEMSLAM_JSON_ENUM(SceneKind, SceneKindName, ParseSceneKind)

// SynthOptions: libs/synth's own codec (semslam/synth/synth_options_json.h, included above).
void to_json(nlohmann::json& j, const SynthSummary& s);

}  // namespace semslam::synth

namespace semslam::io {
// run.json "results" of a --compare run (eval_ate, eval_completeness, eval_objects, mvs_depth):
// its row count (written is not in run.json). In io, where ComparisonSummary is, for ADL.
void to_json(nlohmann::json& j, const ComparisonSummary& s);
}  // namespace semslam::io
