// What the `dataset` tool does, as library calls: a summary of an opened dataset (`dataset info`)
// and a TUM-layout copy of any supported dataset (`dataset convert --to tum`).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "semslam/core/camera.h"
#include "semslam/core/progress.h"
#include "semslam/core/status.h"
#include "semslam/datasets/frame_source.h"

namespace semslam::datasets {

struct SummaryOptions {
  // Depth statistics come from this many frames spread evenly over the sequence (decoded).
  size_t depth_samples = 5;
  Status Check() const;
};

struct DatasetSummary {
  std::string layout;
  std::filesystem::path root;
  size_t frames = 0;
  int64_t first_stamp_ns = 0, last_stamp_ns = 0;
  double duration_s = 0;  // last - first stamp
  double rate_hz = 0;     // 1 / median frame interval
  Camera camera;
  bool has_depth = false;
  bool depth_registered_to_color = true;
  double depth_units_per_metre = 0;
  // Over the sampled frames (all valid pixels pooled): fraction valid, min / median / max metres.
  size_t depth_frames_sampled = 0;
  double depth_valid_fraction = 0;
  double depth_min_m = 0, depth_median_m = 0, depth_max_m = 0;
  size_t imu_samples = 0;
  double imu_rate_hz = 0;  // 1 / median sample interval
  bool imu_has_gyro = false;
  std::optional<Rigid3d> imu_from_cam;
  std::optional<Eigen::Vector3d> gravity_world;
  size_t gt_poses = 0;
  size_t frames_with_gt = 0;
  double gt_coverage = 0;  // frames_with_gt / frames
  std::vector<Diagnostic> diagnostics;
  bool has_errors() const;
};

// Besides the source's own diagnostics: every frame file checked without decoding
// (FrameSource::VerifyFrameFiles: containers, colour size, depth type and size), the first and
// last frames and the depth samples decoded; their failures are error diagnostics naming the file.
Expected<DatasetSummary> SummarizeDataset(const FrameSource& source, const SummaryOptions& options = {});
// One JSON object: layout, root, frames, duration_s, rate_hz, resolution [w, h], camera {...},
// depth {...}, imu {...}, ground_truth {...}, diagnostics [{severity, code, message}].
std::string SummaryToJson(const DatasetSummary& summary);
// Human-readable, a few lines.
std::string SummaryToText(const DatasetSummary& summary);

struct ConvertOptions {
  std::filesystem::path input;
  std::filesystem::path output;
  std::string to = "tum";  // "tum" or "colmap" (a COLMAP workspace with known poses)
  OpenOptions open;        // how the input is read (layout, association tolerance)
  bool overwrite = false;  // replace an existing non-empty output folder
  // Frame selection (SelectFrameIndices, as fuse_tsdf and vio_run): frames first_frame,
  // first_frame + stride, ... (at most max_frames, 0 = all). With a selection, GT poses and IMU
  // samples are kept over the selected frames' time span (plus the one sample either side).
  size_t first_frame = 0;
  size_t stride = 1;
  size_t max_frames = 0;
  ProgressCallback progress = SilentProgress();
  Status Check() const;
};

struct ConvertSummary {
  std::string input_layout;
  size_t frames = 0;
  size_t gt_poses = 0;
  size_t imu_samples = 0;
  size_t depth_pixels_clipped = 0;  // valid depth beyond 65535 / 5000 = 13.1 m, written as 0
  std::vector<Diagnostic> input_diagnostics;
};

// Writes OUT/{rgb/,depth/,rgb.txt,depth.txt,groundtruth.txt,calibration.yaml,camera.txt} of the
// selected frames (and
// imu.csv or accelerometer.txt when the input has IMU data): colour as PNG, depth as 16-bit PNG
// at 5000 units per metre, frame names kept ("rgb/<name>.png"), stamps exact (6 decimals when
// every stamp is a whole microsecond, else 9), GT as world_from_cam. The folder is built under
// a temporary name and renamed at the end, so OUT is complete or absent.
// With to == "colmap": OUT/images/<name>.png and OUT/sparse/{cameras,images,points3D}.txt instead
// (WriteColmapConversion in dataset_ops.cc: one PINHOLE camera, the frames with a GT pose as
// world-to-camera qvec / tvec, empty points3D), the workspace `mvs_depth --workspace` reads.
Expected<ConvertSummary> ConvertDataset(const ConvertOptions& options);
// The output rule ConvertDataset applies: `output` absent, an empty folder, or (with overwrite)
// any folder. Callers that stage the output elsewhere check the real folder with it first.
Status CheckConvertOutput(const ConvertOptions& options);

// One frame of a posed RGB-D folder to write (WritePosedRgbdFolder).
struct PosedRgbdView {
  std::string name;                  // the file stem: images/<name>.png, depth/<name>.<ext of depth_file>
  ColorImage color;                  // written as images/<name>.png
  std::filesystem::path depth_file;  // an existing depth file: 16-bit PNG (millimetres) or PFM (metres)
  Rigid3d world_from_cam;
};

// Writes `root` in the posed_rgbd layout (docs/datasets.md), so every tool opens it as a dataset
// (mvs_depth's depth maps handed to fuse_tsdf): images/<name>.png, depth/<name>.{png,pfm} (a
// relative link to depth_file, a copy where links fail), K.txt (the camera's pinhole intrinsics)
// and poses.txt with one camera-to-world matrix per image in the frame order the reader gives the
// names (PosedRgbdFrameOrder). Errors: no views, a camera with distortion, a name that is empty or
// holds a path separator, two names the reader would take as one frame number (0090 and 090).
Status WritePosedRgbdFolder(const std::filesystem::path& root, const Camera& camera,
                            const std::vector<PosedRgbdView>& views);

}  // namespace semslam::datasets
