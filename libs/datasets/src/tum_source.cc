// TUM RGB-D family: TUM (rgb.txt/depth.txt/groundtruth.txt/accelerometer.txt), ETH3D SLAM
// (+ calibration.txt, imu.txt), semslam's synthetic layout (+ calibration.yaml, imu.csv,
// semslam_synth.json), `dataset convert` output, and ICL-NUIM in its TUM-compatible layout.
#include <algorithm>
#include <limits>
#include <cmath>
#include <fstream>
#include <regex>

#include <nlohmann/json.hpp>

#include "semslam/core/file_util.h"
#include "semslam/io/calibration_io.h"
#include "semslam/io/imu_io.h"
#include "semslam/io/trajectory_io.h"
#include "spec_source.h"

namespace semslam::datasets::internal {
namespace fs = std::filesystem;

namespace {

struct ListItem {
  int64_t t_ns;
  std::string rel;
};

std::vector<ListItem> ToItems(const std::vector<StampedEntry>& e) {
  std::vector<ListItem> v;
  for (const auto& x : e) v.push_back({x.t_ns, x.fields[0]});
  std::stable_sort(v.begin(), v.end(), [](const ListItem& a, const ListItem& b) { return a.t_ns < b.t_ns; });
  return v;
}

// Greedy association as TUM's associate.py: all (rgb, depth) pairs with |t_rgb - (t_depth +
// offset)| <= max_diff, best first, each stamp used once. Returns pairs sorted by rgb stamp.
// No sum overflows: stamps are in core's stamp range and offset and max_diff within
// OpenOptions::kMaxTimeToleranceS (fuzz_dataset_tum: a stamp of -2^63 ns once overflowed t - max_diff).
std::vector<std::pair<size_t, size_t>> Associate(const std::vector<ListItem>& rgb, const std::vector<ListItem>& depth,
                                                 int64_t offset_ns, int64_t max_diff_ns) {
  struct Cand {
    int64_t diff;
    size_t i, j;
  };
  std::vector<Cand> cands;
  std::vector<int64_t> dt;
  for (const auto& d : depth) dt.push_back(d.t_ns + offset_ns);
  for (size_t i = 0; i < rgb.size(); ++i) {
    auto lo = std::lower_bound(dt.begin(), dt.end(), rgb[i].t_ns - max_diff_ns);
    const int64_t hi = rgb[i].t_ns + max_diff_ns;
    for (auto it = lo; it != dt.end() && *it <= hi; ++it)
      cands.push_back({std::llabs(*it - rgb[i].t_ns), i, static_cast<size_t>(it - dt.begin())});
  }
  std::stable_sort(cands.begin(), cands.end(), [](const Cand& a, const Cand& b) { return a.diff < b.diff; });
  std::vector<bool> ui(rgb.size(), false), uj(depth.size(), false);
  std::vector<std::pair<size_t, size_t>> out;
  for (const auto& c : cands) {
    if (ui[c.i] || uj[c.j]) continue;
    ui[c.i] = uj[c.j] = true;
    out.push_back({c.i, c.j});
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string Stem(const std::string& rel) { return fs::path(rel).stem().string(); }

// Intrinsics of the three TUM Kinects (vision.in.tum.de/data/datasets/rgbd-dataset/file_formats),
// with the published distortion d0..d4 = k1 k2 p1 p2 k3 (the digits of ORB-SLAM2's TUM1/TUM2.yaml):
// freiburg1 and 2 radtan, freiburg3 (images undistorted by TUM) pinhole. The depth is registered to
// the distorted colour image, so a pixel's depth back-projects through the same model (features
// are undistorted through it, the images never).
std::optional<Camera> TumCameraFromName(const fs::path& root, int* which) {
  // The sequence folder's name, e.g. rgbd_dataset_freiburg1_xyz.
  fs::path norm = fs::absolute(root).lexically_normal();
  if (norm.filename().empty()) norm = norm.parent_path();
  const std::string name = LowerCase(norm.filename().string());
  static const std::regex re("(freiburg|fr)([123])([^0-9]|$)");
  int found = 0;
  for (auto it = std::sregex_iterator(name.begin(), name.end(), re); it != std::sregex_iterator(); ++it)
    found = (*it)[2].str()[0] - '0';
  if (found == 0) return std::nullopt;
  *which = found;
  switch (found) {
    case 1: {
      Camera c = Camera::Pinhole(640, 480, 517.3, 516.5, 318.6, 255.3);
      c.model = CameraModel::kRadTan;
      c.distortion = {0.262383, -0.953104, -0.005358, 0.002628, 1.163314};
      return c;
    }
    case 2: {
      Camera c = Camera::Pinhole(640, 480, 520.9, 521.0, 325.1, 249.7);
      c.model = CameraModel::kRadTan;
      c.distortion = {0.231222, -0.784899, -0.003257, -0.000105, 0.917205};
      return c;
    }
    default:
      return Camera::Pinhole(640, 480, 535.4, 539.2, 320.1, 247.6);
  }
}

Status LoadCameraTxt(const fs::path& p, SourceSpec* spec) {
  SEMSLAM_ASSIGN_OR_RETURN(std::vector<double> v, ReadNumbers(p));
  if (v.size() < 4)
    return ParseError(p.string(), 0, "expected fx fy cx cy [d0..d4], found " + std::to_string(v.size()) + " numbers");
  spec->camera = Camera::Pinhole(0, 0, v[0], v[1], v[2], v[3]);
  bool dist = false;
  for (size_t k = 4; k < v.size() && k < 9; ++k) {
    spec->camera.distortion[k - 4] = v[k];
    dist = dist || v[k] != 0.0;
  }
  if (dist) spec->camera.model = CameraModel::kRadTan;
  return Status::Ok();
}

Status LoadGroundTruthTum(const fs::path& p, SourceSpec* spec) {
  if (!CheckFiniteNumbers(p, spec, "ground truth")) return Status::Ok();
  io::TrajectoryReadOptions o;
  o.format = io::TrajectoryFormat::kTum;
  auto gt = io::ReadTrajectory(p, o);
  if (!gt.ok()) {
    spec->Add(Severity::kError, "gt_unreadable", gt.status().message());
    return Status::Ok();
  }
  if (!gt->empty()) {
    // Seconds/ns mix-up in the GT file.
    const double t0 = NsToSeconds(gt->start_ns());
    if (t0 > 1e11)
      spec->Add(Severity::kError, "stamp_units",
                p.string() + ": GT stamps such as " + std::to_string(t0) +
                    " look like nanoseconds, but the TUM format holds seconds");
    spec->gt = std::move(gt).value();
  }
  return Status::Ok();
}

// accelerometer.txt (TUM: "t ax ay az") or the plain / ETH3D imu.txt ("t gx gy gz ax ay az",
// docs/formats.md: exactly 7 values per line, stamps strictly increasing).
Status LoadTextImu(const fs::path& p, bool has_gyro, SourceSpec* spec) {
  SEMSLAM_ASSIGN_OR_RETURN(auto entries, ReadStampedList(p, has_gyro ? 0 : 3, spec));  // imu.txt: counted below
  ImuSamples imu;
  long prev_line = 0;
  for (const auto& e : entries) {
    if (has_gyro && e.fields.size() != 6)
      return ParseError(p.string(), e.line,
                        "expected 7 values (timestamp gx gy gz ax ay az), found " + std::to_string(e.fields.size() + 1));
    if (has_gyro && !imu.empty() && e.t_ns <= imu.back().t_ns)
      return ParseError(p.string(), e.line,
                        std::string(e.t_ns == imu.back().t_ns ? "duplicated" : "unsorted") + " stamp " + e.stamp_text +
                            " (not after the stamp at line " + std::to_string(prev_line) + ")");
    prev_line = e.line;
    double v[6] = {0, 0, 0, 0, 0, 0};
    const size_t n = has_gyro ? 6 : 3;
    for (size_t k = 0; k < n; ++k) {
      if (!ParseDouble(e.fields[k], &v[k]))
        return ParseError(p.string(), e.line, "expected a finite number, found '" + e.fields[k] + "'");
    }
    ImuSample s;
    s.t_ns = e.t_ns;
    if (has_gyro) {
      s.gyro_rad_s = Eigen::Vector3d(v[0], v[1], v[2]);
      s.accel_m_s2 = Eigen::Vector3d(v[3], v[4], v[5]);
    } else {
      s.accel_m_s2 = Eigen::Vector3d(v[0], v[1], v[2]);
    }
    imu.push_back(s);
  }
  spec->imu = std::move(imu);
  spec->imu_has_gyro = has_gyro;
  return Status::Ok();
}

// The synth generator's semslam_synth.json: gravity in the world frame and whether the depth is
// noise-free. A missing file reads as neither; malformed JSON is a warning.
void ReadSynthMetadata(const fs::path& root, SourceSpec* spec) {
  if (!fs::exists(root / "semslam_synth.json")) return;
  auto text = ReadFileToString(root / "semslam_synth.json");
  if (text.ok()) {
    const auto j = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded()) {
      spec->Add(Severity::kWarning, "unreadable_file", (root / "semslam_synth.json").string() + ": not valid JSON");
    } else {
      for (const char* key : {"gravity_world", "gravity"}) {
        const nlohmann::json* g = nullptr;
        if (j.contains(key))
          g = &j[key];
        else if (j.contains("scene") && j["scene"].is_object() && j["scene"].contains(key))
          g = &j["scene"][key];
        if (g && g->is_array() && g->size() == 3 && (*g)[0].is_number()) {
          spec->gravity_world = Eigen::Vector3d((*g)[0].get<double>(), (*g)[1].get<double>(), (*g)[2].get<double>());
          break;
        }
      }
      // options.depth_noise.enabled == false: the renderer's exact depth (`dataset synth` without
      // --depth_noise). Absent or not a boolean: not declared noise-free.
      const nlohmann::json* dn = nullptr;
      if (j.contains("options") && j["options"].is_object() && j["options"].contains("depth_noise"))
        dn = &j["options"]["depth_noise"];
      spec->depth_noise_free = dn && dn->is_object() && dn->contains("enabled") && (*dn)["enabled"].is_boolean() &&
                               !(*dn)["enabled"].get<bool>();
    }
  }
}

}  // namespace

Status LoadTum(const fs::path& root, const OpenOptions& options, const std::string& layout, SourceSpec* spec) {
  spec->layout = layout;
  spec->root = root;
  const fs::path rgb_txt = root / "rgb.txt", depth_txt = root / "depth.txt";
  if (!fs::exists(rgb_txt)) return NotFound(rgb_txt.string() + ": missing (TUM layout needs rgb.txt)");
  SEMSLAM_ASSIGN_OR_RETURN(auto rgb_e, ReadStampedList(rgb_txt, 1, spec));
  const auto rgb = ToItems(rgb_e);
  std::vector<ListItem> depth;
  if (fs::exists(depth_txt)) {
    SEMSLAM_ASSIGN_OR_RETURN(auto depth_e, ReadStampedList(depth_txt, 1, spec));
    depth = ToItems(depth_e);
  }
  spec->has_depth = !depth.empty();

  if (spec->has_depth) {
    const int64_t off = SecondsToNs(options.time_offset_s);
    const auto pairs = Associate(rgb, depth, off, SecondsToNs(options.max_time_diff_s));
    for (const auto& [i, j] : pairs)
      spec->frames.push_back({rgb[i].t_ns, Stem(rgb[i].rel), root / rgb[i].rel, {}, root / depth[j].rel});
    if (!rgb.empty()) {
      const int64_t r0 = rgb.front().t_ns, r1 = rgb.back().t_ns;
      const int64_t d0 = depth.front().t_ns + off, d1 = depth.back().t_ns + off;
      if (d1 < r0 || d0 > r1) {
        spec->Add(Severity::kError, "rgb_depth_no_overlap",
                  rgb_txt.string() + " (" + FormatNsAsSeconds(r0, 6) + ".." + FormatNsAsSeconds(r1, 6) + " s) and " +
                      depth_txt.string() + " (" + FormatNsAsSeconds(d0, 6) + ".." + FormatNsAsSeconds(d1, 6) +
                      " s, offset included) do not overlap in time");
      } else if (pairs.size() < rgb.size()) {
        char buf[512];
        std::snprintf(buf, sizeof(buf),
                      "%zu of %zu colour frames in %s have no depth frame within %.3f s (offset %.3f s) and are "
                      "left out",
                      rgb.size() - pairs.size(), rgb.size(), rgb_txt.string().c_str(), options.max_time_diff_s,
                      options.time_offset_s);
        spec->Add(pairs.empty() ? Severity::kError : Severity::kWarning, "association_partial", buf);
      }
    }
  } else {
    for (const auto& r : rgb) spec->frames.push_back({r.t_ns, Stem(r.rel), root / r.rel, {}, {}});
    spec->Add(Severity::kInfo, "no_depth", root.string() + ": no depth.txt; colour-only sequence");
  }

  // Camera.
  const fs::path calib_yaml = root / "calibration.yaml";
  const fs::path camera_txt = root / "camera.txt";
  const fs::path calib_txt = root / "calibration.txt";
  int kinect = 0;
  if (fs::exists(calib_yaml)) {
    SEMSLAM_ASSIGN_OR_RETURN(io::Calibration c, io::ReadCalibrationYaml(calib_yaml));
    spec->camera = c.camera;
    spec->depth_units_per_metre = c.depth_units_per_metre;
    spec->imu_from_cam = c.imu_from_cam;
    spec->imu_noise = c.imu_noise;
    spec->imu_time_offset_s = c.imu_time_offset_s;
  } else if (fs::exists(camera_txt)) {
    SEMSLAM_RETURN_IF_ERROR(LoadCameraTxt(camera_txt, spec));
  } else if (fs::exists(calib_txt)) {
    SEMSLAM_RETURN_IF_ERROR(LoadCameraTxt(calib_txt, spec));  // ETH3D: "fx fy cx cy"
  } else if (auto cam = TumCameraFromName(root, &kinect)) {
    spec->camera = *cam;
    spec->Add(Severity::kInfo, "camera_from_name",
              "intrinsics of the TUM freiburg" + std::to_string(kinect) +
                  " Kinect (from the folder name)" + (kinect == 3 ? std::string(", pinhole")
                                                              : std::string(", radtan k1 k2 p1 p2 k3 as published")));
  } else {
    spec->camera = Camera::Pinhole(640, 480, 525.0, 525.0, 319.5, 239.5);
    spec->Add(Severity::kWarning, "camera_defaulted",
              root.string() +
                  ": no calibration.yaml, camera.txt or calibration.txt and no freiburg1/2/3 in the "
                  "folder name; using the ROS default Kinect intrinsics 525/525/319.5/239.5");
  }
  if (spec->camera.width > 0) {
    // Intrinsics from a name or text file carry no size: take it from the images.
    if (!fs::exists(calib_yaml)) spec->camera.width = spec->camera.height = 0;
  }

  // Ground truth.
  if (fs::exists(root / "groundtruth.txt")) SEMSLAM_RETURN_IF_ERROR(LoadGroundTruthTum(root / "groundtruth.txt", spec));

  // IMU.
  if (fs::exists(root / "imu.csv")) {
    auto imu = io::ReadImuCsv(root / "imu.csv");
    if (!imu.ok()) {
      spec->Add(Severity::kError, "unreadable_file", imu.status().message());
    } else {
      spec->imu = std::move(imu).value();
    }
  } else if (fs::exists(root / "imu.txt")) {
    SEMSLAM_RETURN_IF_ERROR(LoadTextImu(root / "imu.txt", /*has_gyro=*/true, spec));
    // The plain imu.txt is in the camera frame unless calibration.yaml says otherwise (ETH3D's
    // extrinsic is not read: left unknown there).
    if (!spec->imu_from_cam && layout != "eth3d") {
      spec->imu_from_cam = Rigid3d::Identity();
      spec->Add(Severity::kInfo, "imu_in_camera_frame",
                (root / "imu.txt").string() + ": IMU frame taken as the camera frame (no imu_from_cam in calibration.yaml)");
    }
  } else if (fs::exists(root / "accelerometer.txt")) {
    SEMSLAM_RETURN_IF_ERROR(LoadTextImu(root / "accelerometer.txt", /*has_gyro=*/false, spec));
    spec->Add(Severity::kInfo, "imu_accelerometer_only",
              (root / "accelerometer.txt").string() + ": accelerometer only (Kinect tilt sensor); no gyro readings");
  }

  if (layout == "synth") ReadSynthMetadata(root, spec);
  return Status::Ok();
}

// ICL-NUIM, TUM-compatible release: rgb/, depth/, associations.txt ("t depth/N.png t rgb/N.png"),
// *.gt.freiburg (TUM format). ICL renders with fy = -480 (POV-Ray's left-handed frame). We
// deliver fy = +480 and poses S * T * S with S = diag(1, -1, 1): camera y flips (so the image
// model is the usual one) and the world y flips (so the pose stays a rotation). Points
// reconstructed from these frames are the ICL scene mirrored in y (x, -y, z).
Status LoadIclNuim(const fs::path& root, const OpenOptions& options, SourceSpec* spec) {
  spec->layout = "icl_nuim";
  spec->root = root;
  const fs::path assoc = root / "associations.txt";
  if (fs::exists(assoc)) {
    SEMSLAM_ASSIGN_OR_RETURN(auto entries, ReadStampedList(assoc, 3, spec));
    for (const auto& e : entries) {
      // Either order: "t depth/x.png t rgb/x.png" (ICL) or "t rgb/x.png t depth/x.png" (associate.py).
      std::string a = e.fields[0], b = e.fields[2];
      const bool a_is_depth = LowerCase(a).find("depth") != std::string::npos;
      const std::string rgb_rel = a_is_depth ? b : a, depth_rel = a_is_depth ? a : b;
      int64_t t = e.t_ns;
      if (a_is_depth) {
        auto t2 = ParseSecondsToNs(e.fields[1]);
        if (!t2.ok())
          return ParseError(assoc.string(), e.line, "expected the colour stamp, found '" + e.fields[1] + "'");
        t = *t2;
      }
      spec->frames.push_back({t, Stem(rgb_rel), root / rgb_rel, {}, root / depth_rel});
    }
  } else if (fs::exists(root / "rgb.txt")) {
    SEMSLAM_RETURN_IF_ERROR(LoadTum(root, options, "icl_nuim", spec));
    spec->gt.reset();
    spec->diagnostics.erase(std::remove_if(spec->diagnostics.begin(), spec->diagnostics.end(),
                                           [](const Diagnostic& d) {
                                             return d.code == "camera_defaulted" || d.code == "camera_from_name";
                                           }),
                            spec->diagnostics.end());
  } else {
    return NotFound(root.string() + ": ICL-NUIM layout needs associations.txt (or rgb.txt and depth.txt)");
  }
  spec->camera = Camera::Pinhole(0, 0, 481.2, 480.0, 319.5, 239.5);
  spec->depth_units_per_metre = 5000.0;
  spec->Add(Severity::kInfo, "icl_fy_converted",
            "ICL-NUIM fy = -480 converted to +480; poses are S*T*S with S = diag(1,-1,1) (world y mirrored)");

  // Ground truth: *.gt.freiburg, else groundtruth.txt.
  fs::path gt_path;
  for (const auto& e : fs::directory_iterator(root)) {
    const std::string n = e.path().filename().string();
    if (n.size() > 12 && n.substr(n.size() - 12) == ".gt.freiburg") {
      if (gt_path.empty() || n < gt_path.filename().string()) gt_path = e.path();
    }
  }
  if (gt_path.empty() && fs::exists(root / "groundtruth.txt")) gt_path = root / "groundtruth.txt";
  if (!gt_path.empty()) {
    SEMSLAM_RETURN_IF_ERROR(LoadGroundTruthTum(gt_path, spec));
    if (spec->gt) {
      Trajectory conv;
      const Eigen::Matrix3d S = Eigen::Vector3d(1, -1, 1).asDiagonal();
      for (size_t i = 0; i < spec->gt->size(); ++i) {
        const Rigid3d& p = spec->gt->pose(i);
        const Eigen::Matrix3d R = S * p.rotation.toRotationMatrix() * S;
        SEMSLAM_RETURN_IF_ERROR(conv.Append(spec->gt->stamp(i), Rigid3d(Eigen::Quaterniond(R), S * p.translation)));
      }
      spec->gt = std::move(conv);
    }
  }
  return Status::Ok();
}

}  // namespace semslam::datasets::internal
