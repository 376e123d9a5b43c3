#include "semslam/datasets/dataset_ops.h"

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "semslam/core/file_util.h"
#include "semslam/datasets/frame_selection.h"
#include "semslam/io/calibration_io.h"
#include "semslam/io/colmap_model.h"
#include "semslam/io/image_io.h"
#include "semslam/io/imu_io.h"
#include "semslam/io/trajectory_io.h"
#include "spec_source.h"

namespace semslam::datasets {
namespace fs = std::filesystem;

Status SummaryOptions::Check() const { return Status::Ok(); }

bool DatasetSummary::has_errors() const {
  for (const auto& d : diagnostics)
    if (d.severity == Severity::kError) return true;
  return false;
}

namespace {

// Adds an error diagnostic for a failed frame read unless one already says it.
void AddReadFailure(const Status& status, std::vector<Diagnostic>* diagnostics) {
  for (const auto& d : *diagnostics)
    if (d.message.find(status.message()) != std::string::npos) return;
  diagnostics->push_back({Severity::kError, internal::FrameFileProblemCode(status), status.message()});
}

// Every frame file's container, colour size and depth type / size (no decoding), then the first
// and last frames decoded completely.
void VerifyFrames(const FrameSource& source, std::vector<Diagnostic>* diagnostics) {
  for (const Diagnostic& d : source.VerifyFrameFiles()) diagnostics->push_back(d);
  if (source.size() == 0) return;
  ReadOptions all;
  all.imu = false;
  for (size_t i : {size_t{0}, source.size() - 1}) {
    auto f = source.Read(i, all);
    if (!f.ok()) AddReadFailure(f.status(), diagnostics);
  }
}

}  // namespace

Expected<DatasetSummary> SummarizeDataset(const FrameSource& source, const SummaryOptions& options) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  DatasetSummary s;
  s.layout = source.layout();
  s.root = source.root();
  s.frames = source.size();
  s.camera = source.camera();
  s.has_depth = source.has_depth();
  s.depth_registered_to_color = source.depth_registered_to_color();
  s.depth_units_per_metre = source.depth_units_per_metre();
  s.diagnostics = source.diagnostics();
  VerifyFrames(source, &s.diagnostics);
  std::vector<int64_t> stamps;
  for (size_t i = 0; i < source.size(); ++i) stamps.push_back(source.stamp(i));
  if (!stamps.empty()) {
    s.first_stamp_ns = stamps.front();
    s.last_stamp_ns = stamps.back();
    s.duration_s = NsToSeconds(s.last_stamp_ns - s.first_stamp_ns);
    const double dt = internal::MedianIntervalSeconds(stamps);
    s.rate_hz = dt > 0 ? 1.0 / dt : 0.0;
  }
  // GT coverage (no decoding: only the per-frame GT lookup).
  ReadOptions meta;
  meta.color = meta.depth = meta.gray = meta.imu = false;
  for (size_t i = 0; i < source.size(); ++i) {
    auto f = source.Read(i, meta);
    if (f.ok() && f->gt_world_from_cam) ++s.frames_with_gt;
  }
  if (source.ground_truth()) s.gt_poses = source.ground_truth()->size();
  s.gt_coverage = s.frames > 0 ? static_cast<double>(s.frames_with_gt) / s.frames : 0.0;

  const ImuSamples& imu = source.imu();
  s.imu_samples = imu.size();
  s.imu_has_gyro = source.imu_has_gyro();
  s.imu_from_cam = source.imu_from_cam();
  s.gravity_world = source.gravity_world();
  if (imu.size() > 1) {
    std::vector<int64_t> t;
    for (const auto& x : imu) t.push_back(x.t_ns);
    const double dt = internal::MedianIntervalSeconds(t);
    s.imu_rate_hz = dt > 0 ? 1.0 / dt : 0.0;
  }

  if (s.has_depth && s.frames > 0 && options.depth_samples > 0) {
    const size_t n = std::min(options.depth_samples, s.frames);
    std::vector<float> valid;
    size_t total = 0;
    ReadOptions ro;
    ro.color = ro.gray = ro.imu = false;
    for (size_t k = 0; k < n; ++k) {
      const size_t i = n == 1 ? s.frames / 2 : k * (s.frames - 1) / (n - 1);
      auto f = source.Read(i, ro);
      if (!f.ok()) {
        AddReadFailure(f.status(), &s.diagnostics);
        continue;
      }
      ++s.depth_frames_sampled;
      total += f->depth.num_pixels();
      for (float d : f->depth.buffer())
        if (d > 0 && std::isfinite(d)) valid.push_back(d);
    }
    if (total > 0) s.depth_valid_fraction = static_cast<double>(valid.size()) / total;
    if (!valid.empty()) {
      std::nth_element(valid.begin(), valid.begin() + valid.size() / 2, valid.end());
      s.depth_median_m = valid[valid.size() / 2];
      auto [mn, mx] = std::minmax_element(valid.begin(), valid.end());
      s.depth_min_m = *mn;
      s.depth_max_m = *mx;
    }
  }
  return s;
}

namespace {

nlohmann::json PoseJson(const Rigid3d& p) {
  return {{"translation", {p.translation.x(), p.translation.y(), p.translation.z()}},
          {"rotation_xyzw", {p.rotation.x(), p.rotation.y(), p.rotation.z(), p.rotation.w()}}};
}

}  // namespace

std::string SummaryToJson(const DatasetSummary& s) {
  nlohmann::json j;
  j["layout"] = s.layout;
  j["root"] = s.root.string();
  j["frames"] = s.frames;
  j["first_stamp_s"] = FormatNsAsSeconds(s.first_stamp_ns, 9);
  j["last_stamp_s"] = FormatNsAsSeconds(s.last_stamp_ns, 9);
  j["duration_s"] = s.duration_s;
  j["rate_hz"] = s.rate_hz;
  j["resolution"] = {s.camera.width, s.camera.height};
  j["camera"] = {{"model", CameraModelName(s.camera.model)},
                 {"width", s.camera.width},
                 {"height", s.camera.height},
                 {"fx", s.camera.fx},
                 {"fy", s.camera.fy},
                 {"cx", s.camera.cx},
                 {"cy", s.camera.cy},
                 {"distortion", s.camera.distortion}};
  j["depth"] = {{"present", s.has_depth},
                {"registered_to_color", s.depth_registered_to_color},
                {"units_per_metre", s.depth_units_per_metre},
                {"frames_sampled", s.depth_frames_sampled},
                {"valid_fraction", s.depth_valid_fraction},
                {"min_m", s.depth_min_m},
                {"median_m", s.depth_median_m},
                {"max_m", s.depth_max_m}};
  j["imu"] = {{"samples", s.imu_samples}, {"rate_hz", s.imu_rate_hz}, {"has_gyro", s.imu_has_gyro}};
  if (s.imu_from_cam) j["imu"]["imu_from_cam"] = PoseJson(*s.imu_from_cam);
  if (s.gravity_world) j["gravity_world"] = {s.gravity_world->x(), s.gravity_world->y(), s.gravity_world->z()};
  j["ground_truth"] = {{"poses", s.gt_poses}, {"frames_with_gt", s.frames_with_gt}, {"coverage", s.gt_coverage}};
  nlohmann::json d = nlohmann::json::array();
  for (const auto& x : s.diagnostics)
    d.push_back({{"severity", SeverityName(x.severity)}, {"code", x.code}, {"message", x.message}});
  j["diagnostics"] = d;
  return j.dump(2);
}

std::string SummaryToText(const DatasetSummary& s) {
  char buf[1024];
  std::ostringstream o;
  o << "dataset     " << s.root.string() << "\n";
  o << "layout      " << s.layout << "\n";
  std::snprintf(buf, sizeof(buf), "frames      %zu over %.3f s (%.3f Hz), t = %s .. %s s\n", s.frames, s.duration_s,
                s.rate_hz, FormatNsAsSeconds(s.first_stamp_ns, 6).c_str(),
                FormatNsAsSeconds(s.last_stamp_ns, 6).c_str());
  o << buf;
  std::snprintf(buf, sizeof(buf), "camera      %s %dx%d fx=%.4f fy=%.4f cx=%.4f cy=%.4f",
                CameraModelName(s.camera.model), s.camera.width, s.camera.height, s.camera.fx, s.camera.fy, s.camera.cx,
                s.camera.cy);
  o << buf;
  if (s.camera.HasDistortion()) {
    std::snprintf(buf, sizeof(buf), " distortion [%g %g %g %g %g]", s.camera.distortion[0], s.camera.distortion[1],
                  s.camera.distortion[2], s.camera.distortion[3], s.camera.distortion[4]);
    o << buf;
  }
  o << "\n";
  if (s.has_depth) {
    std::snprintf(
        buf, sizeof(buf),
        "depth       %g units/m, %s; %zu frames sampled: %.1f%% valid, %.3f / %.3f / %.3f m "
        "(min / median / max)\n",
        s.depth_units_per_metre, s.depth_registered_to_color ? "registered to colour" : "NOT registered to colour",
        s.depth_frames_sampled, 100.0 * s.depth_valid_fraction, s.depth_min_m, s.depth_median_m, s.depth_max_m);
    o << buf;
  } else {
    o << "depth       none\n";
  }
  if (s.imu_samples > 0) {
    std::snprintf(buf, sizeof(buf), "imu         %zu samples at %.1f Hz%s\n", s.imu_samples, s.imu_rate_hz,
                  s.imu_has_gyro ? "" : " (accelerometer only)");
    o << buf;
  } else {
    o << "imu         none\n";
  }
  std::snprintf(buf, sizeof(buf), "gt          %zu poses; %zu of %zu frames covered (%.1f%%)\n", s.gt_poses,
                s.frames_with_gt, s.frames, 100.0 * s.gt_coverage);
  o << buf;
  for (const auto& d : s.diagnostics) o << SeverityName(d.severity) << ": " << d.message << " [" << d.code << "]\n";
  return o.str();
}

Status ConvertOptions::Check() const {
  if (to != "tum" && to != "colmap")
    return InvalidArgument("--to: expected 'tum' or 'colmap', got '" + to + "'");
  if (input.empty()) return InvalidArgument("no input dataset folder given");
  if (output.empty()) return InvalidArgument("no output folder given");
  std::error_code ec;
  if (fs::exists(output, ec) && fs::equivalent(input, output, ec))
    return InvalidArgument("output " + output.string() + " is the input folder");
  if (stride == 0) return InvalidArgument("--stride must be >= 1");
  return open.Check();
}

namespace {

struct TempDirGuard {
  fs::path dir;
  bool keep = false;
  ~TempDirGuard() {
    if (!keep && !dir.empty()) {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  }
};

}  // namespace

Status CheckConvertOutput(const ConvertOptions& options) {
  std::error_code ec;
  if (fs::exists(options.output, ec)) {
    if (!fs::is_directory(options.output, ec))
      return InvalidArgument(options.output.string() + ": exists and is not a folder");
    if (!fs::is_empty(options.output, ec) && !options.overwrite)
      return InvalidArgument(options.output.string() + ": folder exists and is not empty (pass --overwrite)");
  }
  return Status::Ok();
}

namespace {

// Output names: the frames' own names when they are unique file stems, else their stamps; stamps
// with 6 decimals when every frame and GT stamp is a whole microsecond, else 9.
struct ConvertNaming {
  bool use_frame_names = true;
  int decimals = 6;
};

ConvertNaming ChooseNaming(const FrameSource& src, const std::vector<size_t>& frames) {
  std::set<std::string> names;
  bool names_ok = true;
  bool whole_us = true;
  for (size_t i : frames) {
    const std::string n = src.frame_name(i);
    if (n.empty() || n.find('/') != std::string::npos || !names.insert(n).second) names_ok = false;
    if (src.stamp(i) % 1000 != 0) whole_us = false;
  }
  if (src.ground_truth())
    for (int64_t t : src.ground_truth()->stamps())
      if (t % 1000 != 0) whole_us = false;
  return {names_ok, whole_us ? 6 : 9};
}

// rgb/, depth/ (5000 units per metre; depth beyond 13.107 m written as 0 and counted), rgb.txt,
// depth.txt into `dir`.
Status WriteConvertedFrames(const FrameSource& src, const std::vector<size_t>& frames, const ConvertNaming& naming,
                            const ConvertOptions& options, const fs::path& dir, ConvertSummary* sum) {
  std::ostringstream rgb_txt, depth_txt;
  rgb_txt << "# colour images\n# converted by semslam dataset convert from " << src.root().string() << " ("
          << src.layout() << ")\n# timestamp filename\n";
  depth_txt << "# depth images (16-bit PNG, 5000 units per metre, 0 = invalid)\n# converted by semslam dataset "
               "convert from "
            << src.root().string() << " (" << src.layout() << ")\n# timestamp filename\n";
  Progress progress("convert", frames.size(), options.progress);
  const double max_depth_m = 65535.0 / 5000.0;
  for (size_t i : frames) {
    ReadOptions ro;
    ro.imu = false;
    SEMSLAM_ASSIGN_OR_RETURN(RgbdFrame f, src.Read(i, ro));
    const std::string stamp = FormatNsAsSeconds(f.t_ns, naming.decimals);
    const std::string name = naming.use_frame_names ? f.name : stamp;
    const std::string rgb_rel = "rgb/" + name + ".png";
    if (!f.color.empty()) {
      SEMSLAM_RETURN_IF_ERROR(io::WriteColorImage(dir / rgb_rel, f.color));
    } else if (!f.gray.empty()) {
      SEMSLAM_RETURN_IF_ERROR(io::WriteGrayImage(dir / rgb_rel, f.gray));
    } else {
      return Internal("frame " + f.name + " decoded without an image");
    }
    rgb_txt << stamp << " " << rgb_rel << "\n";
    if (src.has_depth() && !f.depth.empty()) {
      for (float& d : f.depth.buffer()) {
        if (d > max_depth_m) {
          d = 0.0f;
          ++sum->depth_pixels_clipped;
        }
      }
      const std::string depth_rel = "depth/" + name + ".png";
      SEMSLAM_RETURN_IF_ERROR(io::WriteDepthPng(dir / depth_rel, f.depth, 5000.0));
      depth_txt << stamp << " " << depth_rel << "\n";
    }
    ++sum->frames;
    if (!progress.Step()) return Status(StatusCode::kCancelled, "convert cancelled");
  }
  SEMSLAM_RETURN_IF_ERROR(AtomicWriteString(dir / "rgb.txt", rgb_txt.str()));
  if (src.has_depth()) SEMSLAM_RETURN_IF_ERROR(AtomicWriteString(dir / "depth.txt", depth_txt.str()));
  return Status::Ok();
}

// imu.csv (or accelerometer.txt for accelerometer-only data); sets the calibration's IMU rate.
Status WriteConvertedImu(const FrameSource& src, const ImuSamples& imu, const fs::path& dir, io::Calibration* calib,
                         ConvertSummary* sum) {
  if (imu.empty()) return Status::Ok();
  std::vector<int64_t> t;
  for (const auto& x : imu) t.push_back(x.t_ns);
  const double dt = internal::MedianIntervalSeconds(t);
  calib->imu_rate_hz = dt > 0 ? 1.0 / dt : 0.0;
  if (src.imu_has_gyro()) {
    SEMSLAM_RETURN_IF_ERROR(io::WriteImuCsv(dir / "imu.csv", imu));
  } else {
    std::ostringstream a;
    a.precision(17);
    a << "# accelerometer data\n# timestamp ax ay az\n";
    for (const auto& x : imu)
      a << FormatNsAsSeconds(x.t_ns, 9) << " " << x.accel_m_s2.x() << " " << x.accel_m_s2.y() << " "
        << x.accel_m_s2.z() << "\n";
    SEMSLAM_RETURN_IF_ERROR(AtomicWriteString(dir / "accelerometer.txt", a.str()));
  }
  sum->imu_samples = imu.size();
  return Status::Ok();
}

// calibration.yaml (+ the IMU files) and TUM's camera.txt line.
Status WriteConvertedCalibration(const FrameSource& src, const std::vector<size_t>& frames, const ImuSamples& imu,
                                 const fs::path& dir, ConvertSummary* sum) {
  io::Calibration calib;
  calib.camera = src.camera();
  calib.depth_units_per_metre = 5000.0;
  calib.imu_from_cam = src.imu_from_cam();
  {
    std::vector<int64_t> t;
    for (size_t i : frames) t.push_back(src.stamp(i));
    const double dt = internal::MedianIntervalSeconds(t);
    calib.camera_rate_hz = dt > 0 ? 1.0 / dt : 0.0;
  }
  SEMSLAM_RETURN_IF_ERROR(WriteConvertedImu(src, imu, dir, &calib, sum));
  SEMSLAM_RETURN_IF_ERROR(io::WriteCalibrationYaml(dir / "calibration.yaml", calib));
  // TUM-style camera line (vision.in.tum.de file formats): fx fy cx cy d0 d1 d2 d3 d4.
  std::ostringstream c;
  c.precision(17);
  const Camera& k = calib.camera;
  c << "# camera of " << k.width << "x" << k.height << " images (model " << CameraModelName(k.model)
    << "); full calibration in calibration.yaml\n# fx fy cx cy d0 d1 d2 d3 d4\n";
  c << k.fx << " " << k.fy << " " << k.cx << " " << k.cy;
  if (k.model == CameraModel::kRadTan)
    for (const double d : k.distortion) c << " " << d;
  else
    c << " 0 0 0 0 0";
  c << "\n";
  return AtomicWriteString(dir / "camera.txt", c.str());
}

// [first, last] of the sorted stamps t that cover [t0, t1]: the last one at or before t0 through
// the first one at or after t1 (all of them when the span lies beyond either end).
std::pair<size_t, size_t> CoveringRange(const std::vector<int64_t>& t, int64_t t0, int64_t t1) {
  if (t.empty()) return {0, 0};
  size_t a = static_cast<size_t>(std::upper_bound(t.begin(), t.end(), t0) - t.begin());
  a = a > 0 ? a - 1 : 0;
  size_t b = static_cast<size_t>(std::lower_bound(t.begin(), t.end(), t1) - t.begin());
  b = std::min(b, t.size() - 1);
  return {a, b};
}

// The GT and IMU samples a selection keeps: those covering the selected frames' time span (every
// sample when the selection is all frames, so a plain convert copies them unchanged).
struct SelectedStreams {
  std::optional<Trajectory> gt;
  ImuSamples imu;
};

Expected<SelectedStreams> SelectStreams(const FrameSource& src, const std::vector<size_t>& frames, bool all) {
  SelectedStreams out;
  out.gt = src.ground_truth();
  out.imu = src.imu();
  if (all || frames.empty()) return out;
  const int64_t t0 = src.stamp(frames.front()), t1 = src.stamp(frames.back());
  if (out.gt && !out.gt->empty()) {
    const auto [a, b] = CoveringRange(out.gt->stamps(), t0, t1);
    Trajectory kept;
    for (size_t k = a; k <= b; ++k) SEMSLAM_RETURN_IF_ERROR(kept.Append(out.gt->stamp(k), out.gt->pose(k)));
    out.gt = std::move(kept);
  }
  if (!out.imu.empty()) {
    std::vector<int64_t> t;
    for (const auto& x : out.imu) t.push_back(x.t_ns);
    const auto [a, b] = CoveringRange(t, t0, t1);
    out.imu = ImuSamples(out.imu.begin() + static_cast<std::ptrdiff_t>(a),
                         out.imu.begin() + static_cast<std::ptrdiff_t>(b) + 1);
  }
  return out;
}

// A COLMAP workspace with known poses: images/<name>.png, sparse/{cameras,images,points3D}.txt (one
// PINHOLE camera, world-to-camera qvec / tvec, no points) of the selected frames that have a
// ground-truth pose (interpolated across gaps up to open.max_gt_gap_s, else the nearest pose within
// open.max_time_diff_s).
Status WriteColmapConversion(const FrameSource& src, const std::vector<size_t>& frames, const ConvertNaming& naming,
                             const std::optional<Trajectory>& gt, const ConvertOptions& options, const fs::path& dir,
                             ConvertSummary* sum) {
  if (!gt || gt->empty())
    return InvalidArgument(options.input.string() + ": --to colmap needs poses and the dataset has no ground truth");
  const Camera& cam = src.camera();
  if (cam.HasDistortion() && cam.model != CameraModel::kRadTan)
    return InvalidArgument(options.input.string() +
                           ": --to colmap writes PINHOLE, OPENCV or FULL_OPENCV cameras and "
                           "the camera has " +
                           CameraModelName(cam.model) + " distortion");
  io::ColmapModel model;
  model.cameras[1] =
      io::ColmapCameraFromPinhole(Camera::Pinhole(cam.width, cam.height, cam.fx, cam.fy, cam.cx, cam.cy), 1);
  if (cam.HasDistortion()) {  // radtan is OpenCV's k1 k2 p1 p2 (k3): COLMAP's OPENCV, or FULL_OPENCV with k3
    const auto& d = cam.distortion;
    std::vector<double>& p = model.cameras[1].params;
    p.insert(p.end(), {d[0], d[1], d[2], d[3]});
    model.cameras[1].model = "OPENCV";
    if (d[4] != 0) {
      p.insert(p.end(), {d[4], 0.0, 0.0, 0.0});
      model.cameras[1].model = "FULL_OPENCV";
    }
  }
  const auto gap = static_cast<int64_t>(options.open.max_gt_gap_s * 1e9);
  const auto nearest = static_cast<int64_t>(options.open.max_time_diff_s * 1e9);
  Progress progress("convert", frames.size(), options.progress);
  for (size_t i : frames) {
    const auto pose = gt->PoseAt(src.stamp(i), PoseLookup::Interpolated(gap, nearest));
    if (pose) {
      ReadOptions ro;
      ro.imu = false;
      ro.depth = false;
      SEMSLAM_ASSIGN_OR_RETURN(RgbdFrame f, src.Read(i, ro));
      io::ColmapImage im;
      im.image_id = static_cast<uint32_t>(model.images.size() + 1);
      im.camera_id = 1;
      im.name = (naming.use_frame_names ? f.name : FormatNsAsSeconds(f.t_ns, naming.decimals)) + ".png";
      im.cam_from_world = pose->Inverse();
      if (!f.color.empty()) {
        SEMSLAM_RETURN_IF_ERROR(io::WriteColorImage(dir / "images" / im.name, f.color));
      } else {
        SEMSLAM_RETURN_IF_ERROR(io::WriteGrayImage(dir / "images" / im.name, f.gray));
      }
      model.images[im.image_id] = std::move(im);
    }
    if (!progress.Step()) return Status(StatusCode::kCancelled, "convert: cancelled");
  }
  if (model.images.empty())
    return InvalidArgument(options.input.string() + ": no selected frame has a ground-truth pose (--max_gt_gap_s " +
                           std::to_string(options.open.max_gt_gap_s) + ")");
  sum->frames = model.images.size();
  sum->gt_poses = model.images.size();
  return io::WriteColmapModel(dir / "sparse", model, /*binary=*/false);
}

}  // namespace

Expected<ConvertSummary> ConvertDataset(const ConvertOptions& options) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  SEMSLAM_RETURN_IF_ERROR(CheckConvertOutput(options));
  std::error_code ec;
  OpenOptions oo = options.open;
  oo.fail_on_error_diagnostics = true;
  SEMSLAM_ASSIGN_OR_RETURN(std::unique_ptr<FrameSource> src, OpenDataset(options.input, oo));
  ConvertSummary sum;
  sum.input_layout = src->layout();
  sum.input_diagnostics = src->diagnostics();
  const FrameSelection selection{options.first_frame, options.stride, options.max_frames};
  SEMSLAM_ASSIGN_OR_RETURN(const std::vector<size_t> frames,
                           SelectFrameIndices(selection, src->size(), options.input.string()));
  SEMSLAM_ASSIGN_OR_RETURN(const SelectedStreams streams, SelectStreams(*src, frames, selection.SelectsAll()));

  const fs::path out_abs = fs::absolute(options.output).lexically_normal();
  TempDirGuard tmp;
  tmp.dir =
      out_abs.parent_path() / (out_abs.filename().string() + ".tmp-" + std::to_string(static_cast<long>(getpid())));
  fs::remove_all(tmp.dir, ec);
  const ConvertNaming naming = ChooseNaming(*src, frames);
  if (options.to == "colmap") {
    SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(tmp.dir / "images"));
    SEMSLAM_RETURN_IF_ERROR(WriteColmapConversion(*src, frames, naming, streams.gt, options, tmp.dir, &sum));
  } else {
    SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(tmp.dir / "rgb"));
    if (src->has_depth()) SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(tmp.dir / "depth"));
    SEMSLAM_RETURN_IF_ERROR(WriteConvertedFrames(*src, frames, naming, options, tmp.dir, &sum));
  }
  if (const auto& gt = streams.gt; gt && options.to == "tum") {
    io::TrajectoryWriteOptions wo;
    wo.format = io::TrajectoryFormat::kTum;
    wo.stamp_decimals = naming.decimals;
    SEMSLAM_RETURN_IF_ERROR(io::WriteTrajectory(tmp.dir / "groundtruth.txt", *gt, wo));
    sum.gt_poses = gt->size();
  }
  if (options.to == "tum")
    SEMSLAM_RETURN_IF_ERROR(WriteConvertedCalibration(*src, frames, streams.imu, tmp.dir, &sum));

  // Commit: replace the output folder by the finished temporary one.
  if (fs::exists(out_abs, ec)) {
    fs::remove_all(out_abs, ec);
    if (ec) return IoError(out_abs.string() + ": cannot replace the existing folder: " + ec.message());
  }
  fs::rename(tmp.dir, out_abs, ec);
  if (ec) return IoError("cannot rename " + tmp.dir.string() + " to " + out_abs.string() + ": " + ec.message());
  tmp.keep = true;
  return sum;
}

namespace {

// dst -> src as a relative symbolic link (the folder can move with its target), a copy where links fail.
Status PosedRgbdLinkOrCopy(const fs::path& src, const fs::path& dst) {
  std::error_code ec;
  fs::remove(dst, ec);
  ec.clear();
  const fs::path target = fs::relative(fs::absolute(src), fs::absolute(dst.parent_path()), ec);
  if (!ec && !target.empty()) {
    fs::create_symlink(target, dst, ec);
    if (!ec) return Status::Ok();
  }
  ec.clear();
  fs::copy_file(src, dst, fs::copy_options::overwrite_existing, ec);
  if (ec)
    return Status(StatusCode::kIoError,
                  "cannot link or copy " + src.string() + " to " + dst.string() + ": " + ec.message());
  return Status::Ok();
}

std::string PosedRgbdPoseLine(const Rigid3d& world_from_cam) {
  const Eigen::Matrix4d m = world_from_cam.ToMatrix();
  std::ostringstream line;
  line.precision(17);
  for (int k = 0; k < 16; ++k) line << (k ? " " : "") << m(k / 4, k % 4);
  return line.str();
}

}  // namespace

Status WritePosedRgbdFolder(const fs::path& root, const Camera& camera, const std::vector<PosedRgbdView>& views) {
  if (views.empty()) return InvalidArgument(root.string() + ": no frames to write as a posed RGB-D folder");
  if (camera.HasDistortion())
    return InvalidArgument(root.string() + ": a posed RGB-D folder holds pinhole images; the camera has " +
                           CameraModelName(camera.model) + " distortion");
  std::vector<fs::path> images;
  for (const PosedRgbdView& v : views) {
    if (v.name.empty() || v.name.find_first_of("/\\") != std::string::npos)
      return InvalidArgument(root.string() + ": frame name '" + v.name + "' is not a file stem");
    images.push_back(root / "images" / (v.name + ".png"));
  }
  std::vector<int64_t> numbers;
  SEMSLAM_ASSIGN_OR_RETURN(const std::vector<size_t> order, internal::PosedRgbdFrameOrder(images, &numbers));
  if (order.size() != views.size())
    return InvalidArgument(root.string() + ": two frame names have the same frame number; the posed RGB-D reader "
                           "would keep one of them");
  SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(root / "images"));
  SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(root / "depth"));
  std::string poses = "# world_from_cam, row-major 4x4, one line per images/ file in frame order\n";
  for (size_t k : order) {
    const PosedRgbdView& v = views[k];
    SEMSLAM_RETURN_IF_ERROR(io::WriteColorImage(images[k], v.color));
    const std::string ext = internal::LowerCase(v.depth_file.extension().string());
    if (ext != ".png" && ext != ".pfm")
      return InvalidArgument(v.depth_file.string() + ": expected a .png or .pfm depth file");
    SEMSLAM_RETURN_IF_ERROR(PosedRgbdLinkOrCopy(v.depth_file, root / "depth" / (v.name + ext)));
    poses += PosedRgbdPoseLine(v.world_from_cam) + "\n";
  }
  std::ostringstream k;
  k.precision(17);
  k << camera.fx << " 0 " << camera.cx << "\n0 " << camera.fy << " " << camera.cy << "\n0 0 1\n";
  SEMSLAM_RETURN_IF_ERROR(AtomicWriteString(root / "K.txt", k.str()));
  return AtomicWriteString(root / "poses.txt", poses);
}

}  // namespace semslam::datasets
