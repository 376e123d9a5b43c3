// Internal: every reader describes its dataset as a SourceSpec (frame list with file paths,
// camera, ground truth, IMU, findings); Finalize() runs the shared checks and wraps it in one
// FrameSource implementation that decodes frames lazily.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "semslam/datasets/frame_source.h"

namespace semslam::datasets::internal {

struct FrameRecord {
  int64_t t_ns = 0;
  std::string name;
  std::filesystem::path color;  // RGB image; empty for grey datasets
  std::filesystem::path gray;   // grey image (EuRoC); empty otherwise
  std::filesystem::path depth;  // empty when the frame has no depth
};

struct SourceSpec {
  std::string layout;
  std::filesystem::path root;
  std::vector<FrameRecord> frames;
  Camera camera;  // width/height 0: taken from the first image
  bool has_depth = true;
  bool depth_registered = true;
  double depth_units_per_metre = 5000.0;
  bool depth_noise_free = false;  // the dataset declares exact depth (synth without depth noise)
  std::vector<uint16_t> invalid_raw = {0, 65535};
  // The size every depth image must have (0: not known): the camera's when depth is registered to
  // colour, else the first depth image's. Set by Finalize; every depth read checks it.
  int depth_width = 0, depth_height = 0;
  std::optional<Trajectory> gt;  // world_from_cam of the colour camera
  // Per-frame GT given by the dataset itself (7-Scenes pose files), same size as frames; when
  // empty the per-frame GT is associated from `gt` by stamp.
  std::vector<std::optional<Rigid3d>> frame_gt;
  ImuSamples imu;
  bool imu_has_gyro = true;
  std::optional<Rigid3d> imu_from_cam;
  std::optional<ImuNoise> imu_noise;
  double imu_time_offset_s = 0;
  std::optional<Eigen::Vector3d> gravity_world;  // reader's; else Finalize reads gravity-direction.txt
  std::vector<Diagnostic> diagnostics;
  std::vector<SkippedFrame> skipped;  // OpenOptions::skip_bad_frames: the frames left out

  void Add(Severity s, std::string code, std::string message) {
    diagnostics.push_back({s, std::move(code), std::move(message)});
  }
};

// Shared checks (sorting, missing files, resolution, sampled depth, GT coverage, IMU overlap,
// stamp units) and the FrameSource wrapper. Fails on error diagnostics when the options say so.
Expected<std::unique_ptr<FrameSource>> Finalize(SourceSpec spec, const OpenOptions& options);

// Detects the layout (options.layout "auto") and runs its reader: the spec before Finalize's checks.
Expected<SourceSpec> LoadSpec(const std::filesystem::path& path, const OpenOptions& options);

// Readers: fill *spec from the folder (which DetectLayout matched, or the user named).
Status LoadTum(const std::filesystem::path& root, const OpenOptions& options, const std::string& layout,
               SourceSpec* spec);  // "tum", "eth3d", "synth"
Status LoadIclNuim(const std::filesystem::path& root, const OpenOptions& options, SourceSpec* spec);
Status LoadSevenScenes(const std::filesystem::path& root, const OpenOptions& options, const std::string& layout,
                       SourceSpec* spec);  // "7scenes", "3dmatch", or "" to decide from the data
Status LoadReplica(const std::filesystem::path& root, const OpenOptions& options, SourceSpec* spec);
Status LoadRedwood(const std::filesystem::path& root, const OpenOptions& options, SourceSpec* spec);
Status LoadEuroc(const std::filesystem::path& root, const OpenOptions& options, SourceSpec* spec);
Status LoadPosedRgbd(const std::filesystem::path& root, const OpenOptions& options, SourceSpec* spec);
// The frame order the posed RGB-D reader gives `images` (positions into it; docs/datasets.md):
// numbered stems by number, else in natural order (NaturalLess); of two images of one number only the first is kept.
// *numbers gets each kept image's frame number. The writer (WritePosedRgbdFolder) uses it too.
Expected<std::vector<size_t>> PosedRgbdFrameOrder(const std::vector<std::filesystem::path>& images,
                                                  std::vector<int64_t>* numbers);
// Calibrated image sets without depth (calibrated_views.cc): Middlebury multi-view (one
// <set>_par.txt) and Strecha (<image>.camera files, in gt_dense_cameras/ or beside the images).
Status LoadMiddleburyMview(const std::filesystem::path& root, const OpenOptions& options, SourceSpec* spec);
Status LoadStrecha(const std::filesystem::path& root, const OpenOptions& options, SourceSpec* spec);
// Detection: the folder's only *_par.txt (empty when none or several); the folder holding
// *.camera files (root/gt_dense_cameras, else root; empty when none).
std::filesystem::path FindMiddleburyParFile(const std::filesystem::path& dir);
std::filesystem::path FindStrechaCameraDir(const std::filesystem::path& dir);

// ---- helpers shared by the readers ----

// Stamp of the frame numbered n in datasets without stamps: round(n * 1e9 / 30) ns (t = n/30 s).
int64_t FrameNumberStamp(int64_t n);
// The frame number written as `digits` in the name of `file` (frame-000123.color.png ->
// 123); an error naming the file when it exceeds core's kMaxFrameNumber.
Expected<int64_t> ParseFrameNumber(const std::string& digits, const std::filesystem::path& file);

// One "<stamp> <path> ..." line of a TUM-style list.
struct StampedEntry {
  int64_t t_ns = 0;
  std::vector<std::string> fields;  // tokens after the stamp
  std::string stamp_text;
  long line = 0;
};
// Reads a TUM-style list ("#" comments, whitespace separated, first token a stamp in seconds).
// Needs at least `min_fields` tokens after the stamp. Adds a "stamp_units" error to *spec when
// the stamps look like nanoseconds written where seconds are expected.
Expected<std::vector<StampedEntry>> ReadStampedList(const std::filesystem::path& path, size_t min_fields,
                                                    SourceSpec* spec);

// Flags lines of a text trajectory with NaN/inf numbers ("gt_non_finite" error, file:line).
// Returns true when the file is clean.
bool CheckFiniteNumbers(const std::filesystem::path& path, SourceSpec* spec, const std::string& what);

// Empty when m (camera-to-world, 4x4) is a finite rigid transform: rotation orthonormal within
// kRigidTolerance (Frobenius norm of R R^T - I), determinant +1, last row 0 0 0 1. Else what is
// wrong ("holds NaN/inf", "rotation is not orthonormal (...)"), with *code set to the diagnostic
// code ("gt_non_finite" or "gt_not_rigid").
constexpr double kRigidTolerance = 1e-2;
std::string RigidTransformProblem(const Eigen::Matrix4d& m, std::string* code);
// Lines of 16 numbers (row-major 4x4 camera-to-world, Replica's traj.txt) checked as above: a
// "gt_not_rigid" error naming file:line. Returns true when every pose is rigid.
bool CheckRigidMatrixLines(const std::filesystem::path& path, SourceSpec* spec);

// Reads a whitespace-separated matrix of rows x 4 numbers (camera-intrinsics 3x3 uses cols=3).
Expected<std::vector<double>> ReadNumbers(const std::filesystem::path& path);

// Median of positive frame intervals in seconds (0 when fewer than 2 stamps).
double MedianIntervalSeconds(const std::vector<int64_t>& stamps);

// Diagnostic code of a failed frame read or file check: "depth_format" (kInvalidArgument: depth
// of the wrong type or size), "resolution_mismatch" (kFailedPrecondition: colour of another
// size), else "unreadable_file".
const char* FrameFileProblemCode(const Status& status);

// Detection helpers.
std::string LowerCase(std::string s);
bool HasFrameFiles7Scenes(const std::filesystem::path& dir);

}  // namespace semslam::datasets::internal
