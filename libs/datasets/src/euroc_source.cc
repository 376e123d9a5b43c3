// EuRoC / ASL: mav0/cam0/{data.csv,data/,sensor.yaml}, mav0/imu0/{data.csv,sensor.yaml},
// ground truth in mav0/state_groundtruth_estimate0/data.csv or a re-estimated GT CSV in a
// groundtruth*/ folder beside mav0/. Stamps are nanoseconds. GT poses are world_from_body (the
// IMU for EuRoC) and are delivered as world_from_cam0 = world_from_body * T_BS(cam0).
#include <algorithm>
#include <fstream>

#include "semslam/core/file_util.h"
#include "semslam/io/calibration_io.h"
#include "semslam/io/imu_io.h"
#include "semslam/io/trajectory_io.h"
#include "spec_source.h"

namespace semslam::datasets::internal {
namespace fs = std::filesystem;

namespace {

fs::path FindGroundTruthCsv(const fs::path& root, const fs::path& mav) {
  const fs::path state = mav / "state_groundtruth_estimate0" / "data.csv";
  if (fs::exists(state)) return state;
  const fs::path mocap = mav / "mocap0" / "data.csv";  // TUM-VI EuRoC export (IMU pose)
  if (fs::exists(mocap)) return mocap;
  std::vector<fs::path> cands;
  std::error_code ec;
  for (const fs::path& d : {root, mav.parent_path()}) {
    for (const auto& e : fs::directory_iterator(d, ec)) {
      const std::string n = LowerCase(e.path().filename().string());
      if (!e.is_directory() || n.find("groundtruth") == std::string::npos) continue;
      for (const auto& f : fs::directory_iterator(e.path(), ec)) {
        const std::string fn = LowerCase(f.path().filename().string());
        if (f.path().extension() == ".csv" && fn.find("original") == std::string::npos) cands.push_back(f.path());
      }
    }
  }
  std::sort(cands.begin(), cands.end());
  return cands.empty() ? fs::path() : cands.front();
}

}  // namespace

Status LoadEuroc(const fs::path& root, const OpenOptions& options, SourceSpec* spec) {
  spec->layout = "euroc";
  spec->root = root;
  const fs::path mav = fs::is_directory(root / "mav0") ? root / "mav0" : root;
  const fs::path cam = mav / "cam0";
  const fs::path list = cam / "data.csv";
  if (!fs::exists(list)) return NotFound(list.string() + ": missing (EuRoC layout needs mav0/cam0/data.csv)");

  std::ifstream in(list);
  std::string line;
  long n = 0;
  size_t seconds_like = 0;
  while (std::getline(in, line)) {
    ++n;
    const std::string t = Trim(line);
    if (t.empty() || t[0] == '#') continue;
    auto tok = SplitString(t, ',');
    if (tok.size() < 2) return ParseError(list.string(), n, "expected '<timestamp [ns]>,<filename>'");
    const std::string st = Trim(tok[0]);
    int64_t stamp;
    if (ParseInt64(st, &stamp)) {
      auto in_range = ParseNanosecondStamp(st);
      if (!in_range.ok()) return ParseError(list.string(), n, in_range.status().message());
    } else {
      auto s = ParseSecondsToNs(st);
      if (!s.ok()) return ParseError(list.string(), n, "expected an integer nanosecond stamp, found '" + st + "'");
      stamp = *s;
      ++seconds_like;
    }
    const std::string file = Trim(tok[1]);
    spec->frames.push_back({stamp, fs::path(file).stem().string(), {}, cam / "data" / file, {}});
  }
  if (seconds_like > 0)
    spec->Add(Severity::kError, "stamp_units",
              list.string() + ": " + std::to_string(seconds_like) +
                  " stamp(s) are decimal seconds, but EuRoC stamps are integer nanoseconds");
  spec->has_depth = false;

  Rigid3d body_from_cam;
  if (fs::exists(cam / "sensor.yaml")) {
    SEMSLAM_ASSIGN_OR_RETURN(io::EurocCameraCalibration c, io::ReadEurocCameraYaml(cam / "sensor.yaml"));
    spec->camera = c.camera;
    body_from_cam = c.body_from_cam;
  } else {
    return NotFound((cam / "sensor.yaml").string() + ": missing (EuRoC camera intrinsics and T_BS)");
  }

  const fs::path imu_csv = mav / "imu0" / "data.csv";
  Rigid3d body_from_imu;
  if (fs::exists(imu_csv)) {
    auto imu = io::ReadImuCsv(imu_csv);
    if (!imu.ok()) {
      spec->Add(Severity::kError, "unreadable_file", imu.status().message());
    } else {
      spec->imu = std::move(imu).value();
    }
    if (fs::exists(mav / "imu0" / "sensor.yaml")) {
      auto ic = io::ReadEurocImuYaml(mav / "imu0" / "sensor.yaml");
      if (ic.ok()) {
        body_from_imu = ic->body_from_imu;
        spec->imu_noise = ic->noise;
      } else {
        spec->Add(Severity::kWarning, "unreadable_file", ic.status().message() + " (IMU extrinsic taken as identity)");
      }
    }
    spec->imu_from_cam = body_from_imu.Inverse() * body_from_cam;
  }

  const fs::path gt_csv = FindGroundTruthCsv(root, mav);
  if (!gt_csv.empty()) {
    if (gt_csv.parent_path().filename() != "state_groundtruth_estimate0")
      spec->Add(Severity::kInfo, "gt_source", "ground truth from " + gt_csv.string() + " (world_from_imu)");
    if (CheckFiniteNumbers(gt_csv, spec, "ground truth")) {
      io::TrajectoryReadOptions o;
      o.format = io::TrajectoryFormat::kEuroc;
      auto gt = io::ReadTrajectory(gt_csv, o);
      if (!gt.ok()) {
        spec->Add(Severity::kError, "gt_unreadable", gt.status().message());
      } else if (!gt->empty()) {
        // The GT body is the IMU (state_groundtruth_estimate0 T_BS is identity in EuRoC).
        spec->gt = gt->RightMultiplied(body_from_imu.Inverse() * body_from_cam);
        spec->gravity_world = Eigen::Vector3d(0, 0, -9.81);
      }
    }
  }
  return Status::Ok();
}

}  // namespace semslam::datasets::internal
