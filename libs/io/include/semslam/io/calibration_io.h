// Calibration files: EuRoC/ASL sensor.yaml (camera or IMU), and semslam's own calibration.yaml.
// Every reader refuses a file over 1 MiB before parsing it (yaml-cpp's tree costs many times the
// text); errors name the file and line; numbers must be finite; width/height integers <= 10^6.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "semslam/core/camera.h"
#include "semslam/core/imu.h"
#include "semslam/core/rigid3.h"
#include "semslam/core/status.h"

namespace semslam::io {

// EuRoC sensor.yaml of a camera: intrinsics [fu fv cu cv], distortion model + coefficients,
// resolution, rate_hz and T_BS (body_from_sensor).
struct EurocCameraCalibration {
  Camera camera;
  Rigid3d body_from_cam;
  double rate_hz = 0;
};
Expected<EurocCameraCalibration> ReadEurocCameraYaml(const std::filesystem::path& path);

// EuRoC sensor.yaml of an IMU: noise densities, rate, T_BS.
struct EurocImuCalibration {
  ImuNoise noise;
  Rigid3d body_from_imu;
  double rate_hz = 0;
};
Expected<EurocImuCalibration> ReadEurocImuYaml(const std::filesystem::path& path);

// semslam's calibration.yaml (written by the synthetic generator and `dataset convert`):
//   camera: {model, width, height, fx, fy, cx, cy, distortion: [..]}
//   depth_units_per_metre: 5000
//   imu_from_cam: {rotation_xyzw: [..], translation: [..]}   (optional)
//   imu_noise: {gyro_noise_density, gyro_random_walk, accel_noise_density, accel_random_walk} (optional)
//   imu_rate_hz, camera_rate_hz (optional)
//   imu_time_offset_s (optional, default 0): t_imu = t_cam + offset (Kalibr's timeshift_cam_imu),
//                     written only when non-zero
struct Calibration {
  Camera camera;
  double depth_units_per_metre = 5000.0;
  std::optional<Rigid3d> imu_from_cam;
  std::optional<ImuNoise> imu_noise;
  double imu_time_offset_s = 0;
  double camera_rate_hz = 0;
  double imu_rate_hz = 0;
};
Expected<Calibration> ReadCalibrationYaml(const std::filesystem::path& path);
Status WriteCalibrationYaml(const std::filesystem::path& path, const Calibration& calibration);

}  // namespace semslam::io
