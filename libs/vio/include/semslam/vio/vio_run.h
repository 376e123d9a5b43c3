// RunVio: RGB-D or visual-inertial odometry (imu: on, or auto = when the dataset has IMU samples) over a dataset folder (any layout the datasets library reads), writing
// the per-frame trajectory and logs. Everything `vio_run` does is callable from here.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "semslam/core/progress.h"
#include "semslam/core/rigid3.h"
#include "semslam/core/skipped_frame.h"
#include "semslam/core/status.h"
#include "semslam/core/timer.h"
#include "semslam/vio/loop_closure.h"
#include "semslam/vio/odometry.h"

namespace semslam::vio {

// LIRIS Kinect v1 calibration, depth sensor -> RGB sensor.
Rigid3d DefaultKinectColorFromDepth();

struct VioRunOptions {
  std::filesystem::path dataset;     // dataset folder (layout detected)
  std::filesystem::path out_dir;     // outputs (created)
  std::string layout = "auto";
  uint64_t seed = 1;
  // Frame selection (datasets::SelectFrameIndices, as fuse_tsdf): frames first_frame,
  // first_frame + stride, ... (at most max_frames, 0 = all). Outputs hold the selected frames only.
  size_t first_frame = 0;
  size_t stride = 1;
  size_t max_frames = 0;
  // Frames whose colour or depth file is missing, corrupt or of the wrong type or size are left
  // out (no pose in trajectory.txt, listed in VioSummary::skipped_frames) with a warning naming
  // the file, instead of failing (datasets::OpenOptions::skip_bad_frames). Frame indices
  // (first_frame, gaps, tracking.txt) count the remaining frames.
  bool skip_bad_frames = false;
  // Dynamic-object filter: a `segment` output folder (labels/<frame name>.png, 16-bit class ids)
  // and the class ids whose pixels are ignored by the front-end. Empty folder = no filter.
  std::filesystem::path labels_dir;
  std::vector<int> dynamic_classes;  // default: person (indoor label set) when labels_dir is set
  // Depth not registered to colour (the datasets library reports it; 7-Scenes raw Kinect):
  //   "register": depth is re-projected into the colour camera with the depth camera intrinsics
  //               depth_f*/depth_c*, the extrinsic color_from_depth and the colour intrinsics
  //               unregistered_color_f*/c* (0 = the dataset's colour intrinsics);
  //   "as_is":    depth is used as if it were registered.
  // Defaults are Kinect v1 as used for 7-Scenes: depth f = 585 (7-Scenes page), colour f = 525,
  // color_from_depth from the LIRIS Kinect calibration (2.6 cm baseline), as in the DSAC* / ACE
  // 7-Scenes setup scripts.
  std::string unregistered_depth = "register";
  double depth_fx = 585, depth_fy = 585, depth_cx = 320, depth_cy = 240;
  double unregistered_color_fx = 525, unregistered_color_fy = 525, unregistered_color_cx = 320,
         unregistered_color_cy = 240;
  Rigid3d color_from_depth = DefaultKinectColorFromDepth();
  // Frame whose poses trajectory.txt holds: "color" (default), "depth" (world_from_depth =
  // world_from_color * color_from_depth), or "auto" = depth when depth was registered here
  // (docs/tools/vio_run.md compares the two on 7-Scenes).
  std::string pose_frame = "color";
  // Depth noise model used for the depth residuals and PnP depth gating:
  //   "auto":   the configured model (depth_noise.*), except when the dataset declares its depth
  //             noise-free (the synth layout written without --depth_noise): then sigma(z) =
  //             noise_free_sigma0_m + noise_free_k_per_m (z - depth_noise.z0_m)^2. Exact depth still
  //             differs from a feature's true depth by the 3x3 median sampling at a sub-pixel corner on
  //             sloped surfaces and by quantization, hence not the 0.2 mm quantization alone (which
  //             rejects most PnP depth inliers and loses tracking). The sensor-like default model
  //             (1.2 mm + 1.9 mm/m^2) is much looser than the actual error there and leaves
  //             translation to the reprojection terms (measured in docs/tools/vio_run.md);
  //   "config": always the configured model.
  std::string depth_noise_source = "auto";
  double noise_free_sigma0_m = 0.0003, noise_free_k_per_m = 0.0002;
  // IMU: "auto" = visual-inertial when the dataset has IMU samples (with gyroscope), "on" = required
  // (an error without), "off" = visual only. The noise densities are the dataset's when it gives
  // them (calibration.yaml / sensor.yaml), else odometry.imu.preintegration.noise; the extrinsic and
  // time offset are the dataset's (identity and 0 where it gives none).
  std::string imu = "auto";  // auto (default), on, off
  // Loop closure (loop_closure.h): "on" (default) or "off". On: every tracked keyframe's ORB
  // features query the keyframe database; accepted loops and the odometry's keyframe chain form a
  // pose graph optimized after the run (4-DoF when the IMU initialization gave gravity, else
  // 6-DoF); trajectory.txt is then the loop-closed estimate, odometry.txt stays the causal one.
  std::string loop_closure = "on";
  std::filesystem::path vocabulary;  // empty: the shipped configs/vio/vocabulary.bin
  LoopDetectorOptions loop;          // config sections "loop" and "loop_orb" (loop.orb)
  PoseGraphOptions pose_graph;
  OdometryOptions odometry;
  ProgressCallback progress;         // null = silent
  Status Check() const;
};

// Options as JSON / YAML (--config, run.json): libs/pipeline (options_codec.h), keys as in
// configs/vio/default.yaml.

struct VioSummary {
  size_t frames = 0;
  size_t keyframes = 0;
  size_t tracked_frames = 0;         // TRACKING or REINITIALIZED
  size_t lost_frames = 0;            // LOST or NOT_INITIALIZED after the first initialization
  size_t reinitializations = 0;
  size_t relocalizations = 0;  // tracking segments after a loss tied back to the map (loop closure on)
  std::vector<std::pair<size_t, size_t>> gaps;  // [first, last] frame index of each tracking gap
  bool depth_registered = true;      // as the dataset reported it
  std::string depth_handling;        // "registered", "register", "as_is"
  std::string pose_frame;            // "color" or "depth"
  std::string depth_noise_model;     // "config" or "noise_free" (what depth_noise_source resolved to)
  std::string layout;
  TimingSummary frontend, tracking, backend, total;
  double mean_features = 0, mean_inliers = 0;
  size_t frames_with_mask = 0;
  size_t inertial_frames = 0;        // posed by the IMU alone (vision failed)
  size_t recovered_frames = 0;       // posed by the keyframe fallback (KeyframeFallbackOptions) instead of a re-initialization
  bool imu_used = false;             // visual-inertial mode requested and IMU samples present
  ImuInitializationInfo imu_initialization;
  double imu_initialization_time_s = 0;  // from the first frame to the initialization (when it passed)
  // Loop closure (run.json "results.loop_closure").
  bool loop_closure = false;
  std::string vocabulary;            // the file loaded
  size_t vocabulary_words = 0;
  double vocabulary_load_ms = 0;
  LoopQueryStats loop_stats;         // queries, candidates, verified, accepted, rejected, ms totals
  double loop_features_ms = 0;       // ORB extraction, all keyframes
  double pose_graph_ms = 0;
  int pose_graph_iterations = 0;
  bool pose_graph_4dof = false;
  std::vector<SkippedFrame> skipped_frames;  // skip_bad_frames: the frames left out
};

// The vocabulary file RunVio loads when VioRunOptions::vocabulary is empty.
std::filesystem::path DefaultVocabularyPath();

// `vio_run --train_vocabulary OUT`: ORB descriptors of every `stride`-th frame of each dataset
// (the project's own synthetic scenes, docs/tools/vio_run.md) -> Vocabulary::Train -> OUT.
struct VocabularyTrainingOptions {
  std::vector<std::filesystem::path> datasets;
  std::filesystem::path out;
  size_t stride = 5;
  OrbExtractionOptions orb;
  VocabularyOptions vocabulary;
  Status Check() const;
};
struct VocabularyTrainingSummary {
  size_t images = 0, descriptors = 0, words = 0, nodes = 0, bytes = 0;
  double seconds = 0;
};
Expected<VocabularyTrainingSummary> TrainVocabularyFromDatasets(const VocabularyTrainingOptions& options);

// Writes out_dir/trajectory.txt (TUM, one pose per input frame, world_from_cam; the final estimate),
// odometry.txt (the causal estimate: each frame's pose when it was tracked), keyframes.txt,
// timings.csv, features.csv, tracking.txt. Fails (kAlgorithmFailed) when no frame could be tracked.
Expected<VioSummary> RunVio(const VioRunOptions& options);

}  // namespace semslam::vio
