#include "semslam/io/calibration_io.h"

#include <cmath>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "number_format.h"
#include "yaml_file.h"
#include "semslam/core/file_util.h"
#include "semslam/core/so3.h"

namespace semslam::io {
namespace fs = std::filesystem;
using internal::FormatDouble;

namespace {

// Reading context: the file name for messages and yaml-cpp's marks for line numbers.
struct Doc {
  std::string file;
  YAML::Node root;
};

long LineOf(const YAML::Node& n) {
  try {
    return n.Mark().line >= 0 ? n.Mark().line + 1 : 0;
  } catch (...) {
    return 0;
  }
}

// Calibration files are a few kB; a larger one is refused before it is parsed (documented in
// calibration_io.h).
Expected<Doc> LoadYaml(const fs::path& path) {
  internal::BoundedYamlSpec spec;
  spec.what = "a calibration file";
  spec.blank_opencv_directives = true;
  spec.parse_error_prefix = "invalid YAML: ";
  Doc doc;
  doc.file = path.string();
  SEMSLAM_ASSIGN_OR_RETURN(doc.root, internal::LoadBoundedYaml(path, spec));
  if (!doc.root.IsMap()) return ParseError(doc.file, 0, "expected a YAML mapping at the top level");
  return doc;
}

Status MissingKey(const Doc& d, const YAML::Node& parent, const std::string& key) {
  return ParseError(d.file, LineOf(parent), "missing key '" + key + "'");
}

Expected<double> GetDouble(const Doc& d, const YAML::Node& parent, const std::string& key) {
  const YAML::Node n = parent[key];
  if (!n) return MissingKey(d, parent, key);
  double v = 0;
  if (!n.IsScalar() || !ParseDouble(Trim(n.Scalar()), &v))
    return ParseError(d.file, LineOf(n), "expected a finite number for '" + key + "'");
  return v;
}

Expected<std::vector<double>> GetVector(const Doc& d, const YAML::Node& parent, const std::string& key,
                                        size_t expected_size) {
  const YAML::Node n = parent[key];
  if (!n) return MissingKey(d, parent, key);
  if (!n.IsSequence())
    return ParseError(d.file, LineOf(n),
                      "expected a list of " + std::to_string(expected_size) + " numbers for '" + key + "'");
  std::vector<double> out;
  for (const auto& item : n) {
    double v = 0;
    if (!item.IsScalar() || !ParseDouble(Trim(item.Scalar()), &v))
      return ParseError(d.file, LineOf(item), "expected a finite number in '" + key + "'");
    out.push_back(v);
  }
  if (expected_size > 0 && out.size() != expected_size)
    return ParseError(d.file, LineOf(n),
                      "expected " + std::to_string(expected_size) + " numbers for '" + key + "', found " +
                          std::to_string(out.size()));
  return out;
}

Expected<std::string> GetString(const Doc& d, const YAML::Node& parent, const std::string& key) {
  const YAML::Node n = parent[key];
  if (!n) return MissingKey(d, parent, key);
  if (!n.IsScalar()) return ParseError(d.file, LineOf(n), "expected a string for '" + key + "'");
  return Trim(n.Scalar());
}

Expected<Rigid3d> RigidFromMatrixValues(const Doc& d, const YAML::Node& where, const std::vector<double>& v) {
  Eigen::Matrix4d m;
  for (int k = 0; k < 16; ++k) m(k / 4, k % 4) = v[static_cast<size_t>(k)];
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  const double err = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (err > 1e-3 || r.determinant() <= 0 || (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
    std::ostringstream ss;
    ss << "T_BS is not a rigid transform (|R^T R - I|max = " << err << ", det = " << r.determinant()
       << ", last row must be 0 0 0 1)";
    return ParseError(d.file, LineOf(where), ss.str());
  }
  return Rigid3d::FromMatrix(m);
}

// T_BS: {cols: 4, rows: 4, data: [16 numbers]} (body_from_sensor).
Expected<Rigid3d> ReadTbs(const Doc& d) {
  const YAML::Node t = d.root["T_BS"];
  if (!t) return MissingKey(d, d.root, "T_BS");
  if (!t.IsMap()) return ParseError(d.file, LineOf(t), "T_BS must be a mapping with rows, cols and data");
  if (t["rows"] && t["cols"]) {
    SEMSLAM_ASSIGN_OR_RETURN(double rows, GetDouble(d, t, "rows"));
    SEMSLAM_ASSIGN_OR_RETURN(double cols, GetDouble(d, t, "cols"));
    if (rows != 4 || cols != 4) return ParseError(d.file, LineOf(t), "T_BS must be 4x4");
  }
  SEMSLAM_ASSIGN_OR_RETURN(std::vector<double> v, GetVector(d, t, "data", 16));
  return RigidFromMatrixValues(d, t["data"], v);
}

Status CheckSensorType(const Doc& d, const std::string& expected) {
  const YAML::Node n = d.root["sensor_type"];
  if (!n) return Status::Ok();
  if (!n.IsScalar() || Trim(n.Scalar()) != expected)
    return ParseError(
        d.file, LineOf(n),
        "sensor_type is '" + (n.IsScalar() ? n.Scalar() : std::string("?")) + "', expected '" + expected + "'");
  return Status::Ok();
}

}  // namespace

Expected<EurocCameraCalibration> ReadEurocCameraYaml(const fs::path& path) {
  SEMSLAM_ASSIGN_OR_RETURN(Doc d, LoadYaml(path));
  SEMSLAM_RETURN_IF_ERROR(CheckSensorType(d, "camera"));
  EurocCameraCalibration out;
  SEMSLAM_ASSIGN_OR_RETURN(std::vector<double> k, GetVector(d, d.root, "intrinsics", 4));
  SEMSLAM_ASSIGN_OR_RETURN(std::vector<double> res, GetVector(d, d.root, "resolution", 2));
  if (d.root["camera_model"]) {
    SEMSLAM_ASSIGN_OR_RETURN(std::string cm, GetString(d, d.root, "camera_model"));
    if (cm != "pinhole")
      return ParseError(d.file, LineOf(d.root["camera_model"]),
                        "camera_model '" + cm + "' is not supported (expected pinhole)");
  }
  Camera& c = out.camera;
  c.fx = k[0];
  c.fy = k[1];
  c.cx = k[2];
  c.cy = k[3];
  // Range first: converting a double outside int to int is undefined.
  if (res[0] != std::floor(res[0]) || res[1] != std::floor(res[1]) || std::abs(res[0]) > 1e6 || std::abs(res[1]) > 1e6)
    return ParseError(d.file, LineOf(d.root["resolution"]),
                      "resolution must be two integers [width, height] of at most 1000000");
  c.width = static_cast<int>(res[0]);
  c.height = static_cast<int>(res[1]);
  c.model = CameraModel::kPinhole;
  if (d.root["distortion_model"]) {
    SEMSLAM_ASSIGN_OR_RETURN(std::string dm, GetString(d, d.root, "distortion_model"));
    if (dm == "none") {
      c.model = CameraModel::kPinhole;
    } else {
      auto model = ParseCameraModel(dm);
      if (!model.ok())
        return ParseError(d.file, LineOf(d.root["distortion_model"]),
                          "distortion_model '" + dm + "' is not supported (expected radial-tangential or equidistant)");
      c.model = *model;
    }
    if (c.model != CameraModel::kPinhole) {
      SEMSLAM_ASSIGN_OR_RETURN(std::vector<double> dist, GetVector(d, d.root, "distortion_coefficients", 4));
      for (size_t i = 0; i < 4; ++i) c.distortion[i] = dist[i];
    }
  }
  SEMSLAM_RETURN_IF_ERROR(c.Check().WithContext(d.file));
  if (d.root["rate_hz"]) {
    SEMSLAM_ASSIGN_OR_RETURN(out.rate_hz, GetDouble(d, d.root, "rate_hz"));
  }
  SEMSLAM_ASSIGN_OR_RETURN(out.body_from_cam, ReadTbs(d));
  return out;
}

Expected<EurocImuCalibration> ReadEurocImuYaml(const fs::path& path) {
  SEMSLAM_ASSIGN_OR_RETURN(Doc d, LoadYaml(path));
  SEMSLAM_RETURN_IF_ERROR(CheckSensorType(d, "imu"));
  EurocImuCalibration out;
  SEMSLAM_ASSIGN_OR_RETURN(out.noise.gyro_noise_density, GetDouble(d, d.root, "gyroscope_noise_density"));
  SEMSLAM_ASSIGN_OR_RETURN(out.noise.gyro_random_walk, GetDouble(d, d.root, "gyroscope_random_walk"));
  SEMSLAM_ASSIGN_OR_RETURN(out.noise.accel_noise_density, GetDouble(d, d.root, "accelerometer_noise_density"));
  SEMSLAM_ASSIGN_OR_RETURN(out.noise.accel_random_walk, GetDouble(d, d.root, "accelerometer_random_walk"));
  SEMSLAM_ASSIGN_OR_RETURN(out.rate_hz, GetDouble(d, d.root, "rate_hz"));
  if (!(out.rate_hz > 0)) return ParseError(d.file, LineOf(d.root["rate_hz"]), "rate_hz must be > 0");
  for (double v : {out.noise.gyro_noise_density, out.noise.gyro_random_walk, out.noise.accel_noise_density,
                   out.noise.accel_random_walk})
    if (!(v >= 0)) return ParseError(d.file, 0, "IMU noise densities must be >= 0");
  SEMSLAM_ASSIGN_OR_RETURN(out.body_from_imu, ReadTbs(d));
  return out;
}

Expected<Calibration> ReadCalibrationYaml(const fs::path& path) {
  SEMSLAM_ASSIGN_OR_RETURN(Doc d, LoadYaml(path));
  Calibration out;
  const YAML::Node cam = d.root["camera"];
  if (!cam) return MissingKey(d, d.root, "camera");
  if (!cam.IsMap()) return ParseError(d.file, LineOf(cam), "'camera' must be a mapping");
  Camera& c = out.camera;
  SEMSLAM_ASSIGN_OR_RETURN(std::string model, GetString(d, cam, "model"));
  auto m = ParseCameraModel(model);
  if (!m.ok()) return ParseError(d.file, LineOf(cam["model"]), m.status().message());
  c.model = *m;
  SEMSLAM_ASSIGN_OR_RETURN(double w, GetDouble(d, cam, "width"));
  SEMSLAM_ASSIGN_OR_RETURN(double h, GetDouble(d, cam, "height"));
  if (w != std::floor(w) || h != std::floor(h) || std::abs(w) > 1e6 || std::abs(h) > 1e6)
    return ParseError(d.file, LineOf(cam), "camera width and height must be integers of at most 1000000");
  c.width = static_cast<int>(w);
  c.height = static_cast<int>(h);
  SEMSLAM_ASSIGN_OR_RETURN(c.fx, GetDouble(d, cam, "fx"));
  SEMSLAM_ASSIGN_OR_RETURN(c.fy, GetDouble(d, cam, "fy"));
  SEMSLAM_ASSIGN_OR_RETURN(c.cx, GetDouble(d, cam, "cx"));
  SEMSLAM_ASSIGN_OR_RETURN(c.cy, GetDouble(d, cam, "cy"));
  if (cam["distortion"]) {
    SEMSLAM_ASSIGN_OR_RETURN(std::vector<double> dist, GetVector(d, cam, "distortion", 0));
    const size_t most = c.model == CameraModel::kRadTan ? 5 : 4;  // radtan: k1 k2 p1 p2 [k3]
    if (dist.size() > most)
      return ParseError(d.file, LineOf(cam["distortion"]),
                        "expected at most " + std::to_string(most) + " distortion coefficients for the " +
                            CameraModelName(c.model) + " model");
    for (size_t i = 0; i < dist.size(); ++i) c.distortion[i] = dist[i];
  } else if (c.model != CameraModel::kPinhole) {
    return MissingKey(d, cam, "distortion");
  }
  SEMSLAM_RETURN_IF_ERROR(c.Check().WithContext(d.file));
  if (d.root["depth_units_per_metre"]) {
    SEMSLAM_ASSIGN_OR_RETURN(out.depth_units_per_metre, GetDouble(d, d.root, "depth_units_per_metre"));
    if (!(out.depth_units_per_metre > 0))
      return ParseError(d.file, LineOf(d.root["depth_units_per_metre"]), "depth_units_per_metre must be > 0");
  }
  if (const YAML::Node t = d.root["imu_from_cam"]) {
    if (!t.IsMap()) return ParseError(d.file, LineOf(t), "'imu_from_cam' must be a mapping");
    SEMSLAM_ASSIGN_OR_RETURN(std::vector<double> q, GetVector(d, t, "rotation_xyzw", 4));
    SEMSLAM_ASSIGN_OR_RETURN(std::vector<double> p, GetVector(d, t, "translation", 3));
    const Eigen::Quaterniond quat(q[3], q[0], q[1], q[2]);
    if (!IsUnitQuaternion(quat, 1e-6))
      return ParseError(d.file, LineOf(t["rotation_xyzw"]), "imu_from_cam rotation_xyzw is not a unit quaternion");
    Rigid3d r;
    r.rotation = internal::NormalizeReadQuaternion(quat);
    r.translation = Eigen::Vector3d(p[0], p[1], p[2]);
    out.imu_from_cam = r;
  }
  if (const YAML::Node n = d.root["imu_noise"]) {
    if (!n.IsMap()) return ParseError(d.file, LineOf(n), "'imu_noise' must be a mapping");
    ImuNoise noise;
    SEMSLAM_ASSIGN_OR_RETURN(noise.gyro_noise_density, GetDouble(d, n, "gyro_noise_density"));
    SEMSLAM_ASSIGN_OR_RETURN(noise.gyro_random_walk, GetDouble(d, n, "gyro_random_walk"));
    SEMSLAM_ASSIGN_OR_RETURN(noise.accel_noise_density, GetDouble(d, n, "accel_noise_density"));
    SEMSLAM_ASSIGN_OR_RETURN(noise.accel_random_walk, GetDouble(d, n, "accel_random_walk"));
    out.imu_noise = noise;
  }
  if (d.root["camera_rate_hz"]) {
    SEMSLAM_ASSIGN_OR_RETURN(out.camera_rate_hz, GetDouble(d, d.root, "camera_rate_hz"));
  }
  if (d.root["imu_rate_hz"]) {
    SEMSLAM_ASSIGN_OR_RETURN(out.imu_rate_hz, GetDouble(d, d.root, "imu_rate_hz"));
  }
  if (d.root["imu_time_offset_s"]) {
    SEMSLAM_ASSIGN_OR_RETURN(out.imu_time_offset_s, GetDouble(d, d.root, "imu_time_offset_s"));
    if (!(std::abs(out.imu_time_offset_s) <= 1.0))
      return ParseError(d.file, LineOf(d.root["imu_time_offset_s"]), "imu_time_offset_s must be within [-1, 1] s");
  }
  return out;
}

Status WriteCalibrationYaml(const fs::path& path, const Calibration& calibration) {
  const Camera& c = calibration.camera;
  SEMSLAM_RETURN_IF_ERROR(c.Check().WithContext("cannot write " + path.string()));
  if (!(calibration.depth_units_per_metre > 0))
    return InvalidArgument("cannot write " + path.string() + ": depth_units_per_metre must be > 0");
  std::ostringstream o;
  o << "# semslam calibration (docs/formats.md). Camera axes: x right, y down, z forward.\n";
  o << "camera:\n";
  o << "  model: " << CameraModelName(c.model) << "\n";
  o << "  width: " << c.width << "\n  height: " << c.height << "\n";
  o << "  fx: " << FormatDouble(c.fx) << "\n  fy: " << FormatDouble(c.fy) << "\n";
  o << "  cx: " << FormatDouble(c.cx) << "\n  cy: " << FormatDouble(c.cy) << "\n";
  // Four coefficients unless radtan's k3 is set (then k1 k2 p1 p2 k3).
  o << "  distortion: [" << FormatDouble(c.distortion[0]) << ", " << FormatDouble(c.distortion[1]) << ", "
    << FormatDouble(c.distortion[2]) << ", " << FormatDouble(c.distortion[3]);
  if (c.distortion[4] != 0.0) o << ", " << FormatDouble(c.distortion[4]);
  o << "]\n";
  o << "depth_units_per_metre: " << FormatDouble(calibration.depth_units_per_metre) << "\n";
  if (calibration.imu_from_cam) {
    const Rigid3d& r = *calibration.imu_from_cam;
    if (!r.rotation.coeffs().allFinite() || !r.translation.allFinite())
      return InvalidArgument("cannot write " + path.string() + ": imu_from_cam is not finite");
    o << "imu_from_cam:\n";
    o << "  rotation_xyzw: [" << FormatDouble(r.rotation.x()) << ", " << FormatDouble(r.rotation.y()) << ", "
      << FormatDouble(r.rotation.z()) << ", " << FormatDouble(r.rotation.w()) << "]\n";
    o << "  translation: [" << FormatDouble(r.translation.x()) << ", " << FormatDouble(r.translation.y()) << ", "
      << FormatDouble(r.translation.z()) << "]\n";
  }
  if (calibration.imu_noise) {
    const ImuNoise& n = *calibration.imu_noise;
    o << "imu_noise:\n";
    o << "  gyro_noise_density: " << FormatDouble(n.gyro_noise_density) << "\n";
    o << "  gyro_random_walk: " << FormatDouble(n.gyro_random_walk) << "\n";
    o << "  accel_noise_density: " << FormatDouble(n.accel_noise_density) << "\n";
    o << "  accel_random_walk: " << FormatDouble(n.accel_random_walk) << "\n";
  }
  if (calibration.camera_rate_hz > 0) o << "camera_rate_hz: " << FormatDouble(calibration.camera_rate_hz) << "\n";
  if (calibration.imu_rate_hz > 0) o << "imu_rate_hz: " << FormatDouble(calibration.imu_rate_hz) << "\n";
  if (calibration.imu_time_offset_s != 0) {
    if (!std::isfinite(calibration.imu_time_offset_s))
      return InvalidArgument("cannot write " + path.string() + ": imu_time_offset_s is not finite");
    o << "imu_time_offset_s: " << FormatDouble(calibration.imu_time_offset_s) << "\n";
  }
  return AtomicWriteString(path, o.str());
}

}  // namespace semslam::io
