// The synthetic sequence generator behind `dataset synth`: scene + trajectory + IMU + rendered
// frames written in the "synth" layout (docs/synth.md):
//   semslam_synth.json (written last; marks the layout), calibration.yaml, rgb.txt, depth.txt,
//   groundtruth.txt (world_from_cam), rgb/<t>.png, depth/<t>.png (16-bit), labels/<t>.png,
//   instances/<t>.png, imu.csv, imu_groundtruth.csv, scene_mesh.ply, labels.csv;
//   terrain adds depth_exact/<t>.pfm (float metres) and, when geo-referenced, geo.json,
//   groundtruth_ecef.txt and geodetic.csv.
// Same options and seed give byte-identical files, whatever the number of threads.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "semslam/core/camera.h"
#include "semslam/core/progress.h"
#include "semslam/core/rigid3.h"
#include "semslam/core/status.h"
#include "semslam/synth/imu_synth.h"
#include "semslam/synth/indoor_scene.h"
#include "semslam/synth/scene.h"
#include "semslam/synth/sensor_noise.h"
#include "semslam/synth/spline.h"
#include "semslam/synth/terrain_scene.h"
#include "semslam/synth/trajectory_gen.h"

namespace semslam::synth {

enum class SceneKind { kIndoor, kTerrain };
const char* SceneKindName(SceneKind kind);  // "indoor", "terrain"
Expected<SceneKind> ParseSceneKind(const std::string& name);

struct SynthOptions {
  std::filesystem::path out_dir;        // required; must be empty, absent, or a previous synth output
  SceneKind scene = SceneKind::kIndoor;
  std::string trajectory = "auto";      // "auto" (indoor: handheld, terrain: survey_nadir) or a style name
  int frames = 300;
  uint64_t seed = 1;
  // Camera. fx/fy <= 0: 525 * width / 640; cx/cy < 0: (width - 1) / 2, (height - 1) / 2.
  int width = 640;
  int height = 480;
  double fx = 0, fy = 0, cx = -1, cy = -1;
  std::string distortion_model = "pinhole";      // "pinhole", "radtan" (k1 k2 p1 p2), "equidistant"
  std::array<double, 4> distortion{0, 0, 0, 0};
  double camera_rate_hz = 30.0;
  // 0: 5000 units per metre indoors (TUM), 200 for terrain (max 327 m).
  double depth_units_per_metre = 0;
  double speed_scale = 1.0;
  double altitude_m = 60.0;        // surveys
  double oblique_deg = 35.0;       // survey_oblique
  ImuSynthOptions imu;             // 200 Hz, noise on (EuRoC ADIS16448 densities)
  DepthNoiseOptions depth_noise;   // off
  ColorNoiseOptions color_noise;   // off
  bool motion_blur = false;        // average of blur_samples renders over the exposure (colour only)
  double exposure_s = 0.01;
  int blur_samples = 5;
  // A dark stretch (the lights out; issue 16's vision-failure segments): colour frames whose stamp
  // lies in [dark_start_s, dark_start_s + dark_duration_s) after the first frame are rendered at
  // dark_brightness of their brightness (before colour noise); depth (an active sensor) and the
  // IMU are unaffected. dark_duration_s 0 = none.
  double dark_start_s = 0, dark_duration_s = 0;
  double dark_brightness = 0.02;
  // A fast rotation (issue 16's vision-failure segment "fast rotation with motion blur"; indoor
  // styles): from fast_rotation_start_s after the first frame for fast_rotation_duration_s the
  // camera turns about the vertical at fast_rotation_rate_rad_s on top of the style's yaw
  // (TrajectoryOptions::fast_rotation_*; raised-cosine ramps of 0.5 s). duration 0 = none.
  double fast_rotation_start_s = 0, fast_rotation_duration_s = 0;
  double fast_rotation_rate_rad_s = 2.5;
  // Indoor: moving objects rendered per frame (docs/synth.md "Moving objects"): 1 = a person-sized
  // box walking along the free space's near edge and back, 2 = also a chair pushed 1 m along its
  // far edge. Their per-frame boxes are in gt_tracks.txt.
  int dynamic_objects = 0;
  IndoorSceneOptions indoor;
  TerrainSceneOptions terrain;
  bool geo_reference = false;      // terrain: WGS84 origin of the local ENU frame
  double origin_lat_deg = 47.3769;
  double origin_lon_deg = 8.5417;
  double origin_alt_m = 408.0;
  ProgressCallback progress;       // optional; returning false cancels

  Status Check() const;
};

// Everything the generator derives from the options before rendering (tests use it directly).
// A moving object (SynthOptions::dynamic_objects): its faces in its own frame (origin on the
// floor under its centre, x along `yaw`), moved along a straight floor path over the sequence.
struct MovingObject {
  uint32_t instance = 0;  // its SceneObject in SynthSetup::scene (which holds none of its faces)
  Scene local;            // faces, labels, instances and materials in the object's frame
  Eigen::Vector3d from = Eigen::Vector3d::Zero(), to = Eigen::Vector3d::Zero();
  double yaw = 0;
  bool back_and_forth = false;  // from -> to -> from (walking), else from -> to (pushed)
  // u in [0, 1]: the sequence's first to last frame.
  Rigid3d WorldFromObject(double u) const;
  OrientedBox3 BoxAt(double u) const;
};

struct SynthSetup {
  Scene scene;
  std::vector<MovingObject> moving;
  PoseSpline spline;            // world_from_imu
  TrajectoryStyle style = TrajectoryStyle::kHandheld;
  Rigid3d imu_from_cam;
  Camera camera;
  double depth_units_per_metre = 5000;
  std::vector<int64_t> frame_stamps_ns;  // 1 s + round(i * 1e6 / rate) us
  std::vector<int64_t> imu_stamps_ns;    // 200 Hz grid from 1 s, covering the frames +- 0.1 s
  Rigid3d WorldFromCam(int64_t t_ns) const;
  double SequenceFraction(int64_t t_ns) const;  // 0 at the first frame, 1 at the last
};
Expected<SynthSetup> PrepareSynth(const SynthOptions& options);

struct SynthSummary {
  std::filesystem::path out_dir;
  size_t frames = 0;
  size_t imu_samples = 0;
  size_t triangles = 0;
  size_t objects = 0;
  std::vector<std::string> classes;  // class names present in the scene
  std::string scene;
  std::string trajectory;
  double duration_s = 0;
  double path_length_m = 0;
  double render_ms_median = 0;  // per frame, all channels
  double total_s = 0;
  Camera camera;
};

Expected<SynthSummary> RunSynth(const SynthOptions& options);

// The resolved options as JSON text (for run.json / semslam_synth.json).
std::string SynthOptionsJson(const SynthOptions& options);

// "1.033333" for 1033333000 ns (6 decimals; frame stamps are whole microseconds).
std::string StampName(int64_t t_ns);

}  // namespace semslam::synth
