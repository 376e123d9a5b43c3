// FrameSource: one interface over every supported dataset layout. Frames are decoded lazily
// (Read(i) loads one frame's files), so a 10,000-frame sequence never sits in memory at once.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "semslam/core/camera.h"
#include "semslam/core/frame.h"
#include "semslam/core/imu.h"
#include "semslam/core/rigid3.h"
#include "semslam/core/skipped_frame.h"
#include "semslam/core/status.h"
#include "semslam/core/trajectory.h"

namespace semslam::datasets {

enum class Severity { kInfo, kWarning, kError };
const char* SeverityName(Severity s);  // "info", "warning", "error"

// A finding on load ("rgb and depth streams do not overlap", "GT covers 40% of the frames").
struct Diagnostic {
  Severity severity = Severity::kWarning;
  std::string code;     // stable machine-readable id, e.g. "gt_partial_coverage"
  std::string message;  // one line, names the file
};

struct OpenOptions {
  std::string layout = "auto";    // "auto" or one of SupportedLayouts()
  double max_time_diff_s = 0.02;  // rgb/depth (and GT) association tolerance
  double time_offset_s = 0.0;     // added to depth stamps before association (TUM)
  // Errors (Severity::kError diagnostics) fail OpenDataset unless this is false.
  bool fail_on_error_diagnostics = true;
  // Ground truth per frame: exact stamp, else interpolated between GT poses at most this far
  // apart, else the nearest GT pose within max_time_diff_s, else none.
  double max_gt_gap_s = 0.1;
  // Leave out every frame whose colour, grey or depth file is missing, fails its container check
  // (PNG chunks and CRCs, JPEG markers), or has the wrong size or type (depth: a 16-bit
  // single-channel PNG of the dataset's depth size), each with one warning naming the file,
  // instead of failing (the tools' --skip_bad_frames). The remaining frames are numbered
  // 0..size()-1 without them; skipped_frames() lists them.
  bool skip_bad_frames = false;

  // The bound of the three times above (max_time_diff_s, |time_offset_s|, max_gt_gap_s): with
  // stamps in core's stamp range, a stamp plus or minus one of them stays within int64.
  static constexpr double kMaxTimeToleranceS = 1e6;

  Status Check() const;
};

// A frame OpenOptions::skip_bad_frames left out (core/skipped_frame.h).
using SkippedFrame = semslam::SkippedFrame;

struct ReadOptions {
  bool color = true;
  bool depth = true;
  bool gray = false;  // also fill RgbdFrame::gray (from colour when the dataset is colour)
  bool imu = true;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;

  virtual std::string layout() const = 0;  // "tum", "icl_nuim", "7scenes", "replica", ...
  virtual std::filesystem::path root() const = 0;
  virtual size_t size() const = 0;
  virtual int64_t stamp(size_t i) const = 0;
  virtual std::string frame_name(size_t i) const = 0;
  // Intrinsics of the colour / grey image that frames are delivered in.
  virtual const Camera& camera() const = 0;
  virtual bool has_depth() const = 0;
  // Depth not registered to colour (7-Scenes raw Kinect): documented per reader.
  virtual bool depth_registered_to_color() const { return true; }
  virtual double depth_units_per_metre() const = 0;
  // True when the dataset declares its depth noise-free (synth without --depth_noise: the
  // renderer's exact depth, quantised only by depth_units_per_metre). Real sensors: false.
  virtual bool depth_noise_free() const { return false; }

  // Decodes frame i. Errors name the file that is missing, unreadable, corrupt or truncated
  // (kParseError), or of the wrong type or size (depth that is not a 16-bit single-channel PNG of
  // the dataset's depth size: kInvalidArgument; colour of another size: kFailedPrecondition).
  virtual Expected<RgbdFrame> Read(size_t i, const ReadOptions& options = {}) const = 0;
  // Checks every frame's image files without decoding them (each file read once): the container
  // (PNG chunks and CRCs, JPEG markers up to EOI), the colour size and the depth type and size.
  // Error diagnostics, one per kind of problem, naming the first files ("unreadable_file",
  // "resolution_mismatch", "depth_format"). `dataset info` runs it; OpenDataset does not.
  virtual std::vector<Diagnostic> VerifyFrameFiles() const { return {}; }

  // world_from_cam of the colour camera, when the dataset has ground truth.
  virtual const std::optional<Trajectory>& ground_truth() const = 0;
  // All IMU samples (empty when the dataset has none) and the camera-IMU extrinsic.
  virtual const ImuSamples& imu() const = 0;
  bool has_imu() const { return !imu().empty(); }
  // imu_from_cam (maps colour-camera points into the IMU frame) when the dataset gives it.
  virtual std::optional<Rigid3d> imu_from_cam() const { return std::nullopt; }
  // The IMU's continuous-time noise densities when the dataset gives them (EuRoC imu0/sensor.yaml,
  // calibration.yaml's imu_noise: the synthetic generator's), and the camera-IMU time offset
  // (t_imu = t_cam + offset; calibration.yaml's imu_time_offset_s, else 0).
  virtual std::optional<ImuNoise> imu_noise() const { return std::nullopt; }
  virtual double imu_time_offset_s() const { return 0.0; }
  // False when the IMU stream carries accelerometer readings only (TUM RGB-D accelerometer.txt):
  // gyro_rad_s is then zero and must not be used.
  virtual bool imu_has_gyro() const { return !imu().empty(); }
  // Gravity in the world frame of ground_truth() when the dataset provides it (EuRoC; synth's
  // semslam_synth.json; a gravity-direction.txt in the folder or its parent, as 7-Scenes scenes
  // carry). Not necessarily unit length: normalise before use.
  virtual std::optional<Eigen::Vector3d> gravity_world() const { return std::nullopt; }

  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }
  // The frames left out at open (OpenOptions::skip_bad_frames); empty without the option.
  const std::vector<SkippedFrame>& skipped_frames() const { return skipped_frames_; }

 protected:
  void SetSkippedFrames(std::vector<SkippedFrame> skipped) { skipped_frames_ = std::move(skipped); }
  void AddDiagnostic(Severity s, std::string code, std::string message) {
    diagnostics_.push_back({s, std::move(code), std::move(message)});
  }

 private:
  std::vector<Diagnostic> diagnostics_;
  std::vector<SkippedFrame> skipped_frames_;
};

// Opens a dataset folder, detecting its layout unless options.layout names one. A folder that
// matches no layout but holds exactly one sub-folder that does (an unpacked archive) opens that.
Expected<std::unique_ptr<FrameSource>> OpenDataset(const std::filesystem::path& path, const OpenOptions& options = {});
std::vector<std::string> SupportedLayouts();
// The dataset's ground truth (world_from_cam of the colour camera) as OpenDataset's
// ground_truth() gives it, read from the index and pose files only: no frame is decoded, so a
// caller that needs only the trajectory (eval_ate --gt FOLDER) links no image codecs. Fails
// (kFailedPrecondition) when the dataset has no ground truth, or (unless
// options.fail_on_error_diagnostics is false) when a ground-truth pose is non-finite, not rigid
// or unreadable (the error diagnostic's message, naming the file).
Expected<Trajectory> ReadGroundTruth(const std::filesystem::path& path, const OpenOptions& options = {});
// The layout a folder looks like, or an error listing what was looked for.
Expected<std::string> DetectLayout(const std::filesystem::path& path);

}  // namespace semslam::datasets
