#include <cmath>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "semslam/core/file_util.h"
#include "semslam/core/so3.h"
#include "semslam/io/calibration_io.h"
#include "semslam/io/imu_io.h"
#include "test_paths.h"
#include "test_util.h"

namespace semslam::io {
namespace {
namespace fs = std::filesystem;
using semslam::testing::CountFiles;
using semslam::testing::ScratchDir;
using semslam::testing::SharedDataDir;
using semslam::testing::WriteText;

// radtan takes a fifth coefficient (k3, TUM's d4) and keeps it through a round trip; a sixth, or a
// fifth for equidistant, is an error naming the file.
TEST(CalibrationIo, RadTanK3RoundTripsAndExtraCoefficientsAreErrors) {
  const fs::path dir = ScratchDir();
  Calibration c;
  c.camera = Camera::Pinhole(640, 480, 517.3, 516.5, 318.6, 255.3);
  c.camera.model = CameraModel::kRadTan;
  c.camera.distortion = {0.262383, -0.953104, -0.005358, 0.002628, 1.163314};
  c.depth_units_per_metre = 5000;
  const fs::path p = dir / "calibration.yaml";
  ASSERT_TRUE(WriteCalibrationYaml(p, c).ok());
  auto b = ReadCalibrationYaml(p);
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  EXPECT_EQ(b->camera.distortion, c.camera.distortion);
  for (const char* bad : {"  model: radtan\n  distortion: [0.1, 0.2, 0, 0, 0.3, 0.4]\n",
                          "  model: equidistant\n  distortion: [0.1, 0.2, 0.3, 0.4, 0.5]\n"}) {
    const fs::path q = dir / "bad.yaml";
    WriteText(q, std::string("camera:\n") + bad +
                     "  width: 640\n  height: 480\n  fx: 500\n  fy: 500\n  cx: 320\n  cy: 240\n"
                     "depth_units_per_metre: 5000\n");
    auto r = ReadCalibrationYaml(q);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_NE(r.status().message().find("bad.yaml"), std::string::npos) << r.status().message();
  }
}

TEST(CalibrationIo, SemslamYamlRoundTripIsExact) {
  const fs::path dir = ScratchDir();
  for (auto model : {CameraModel::kPinhole, CameraModel::kRadTan, CameraModel::kEquidistant}) {
    Calibration c;
    c.camera = Camera::Pinhole(640, 480, 525.123456789, 524.987654321, 319.5, 239.25);
    c.camera.model = model;
    if (model != CameraModel::kPinhole) c.camera.distortion = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05};
    c.depth_units_per_metre = 5000;
    if (model != CameraModel::kPinhole) {
      c.imu_from_cam = Rigid3d(ExpSO3(Eigen::Vector3d(0.1, -0.2, 0.3)), Eigen::Vector3d(0.01, -0.02, 1.0 / 3.0));
      c.imu_noise = ImuNoise{1e-4, 2e-5, 3e-3, 4e-4};
      c.camera_rate_hz = 30;
      c.imu_rate_hz = 200;
    }
    const fs::path p = dir / "calibration.yaml";
    ASSERT_TRUE(WriteCalibrationYaml(p, c).ok());
    auto b = ReadCalibrationYaml(p);
    ASSERT_TRUE(b.ok()) << b.status().ToString();
    EXPECT_EQ(b->camera.model, c.camera.model);
    EXPECT_EQ(b->camera.width, 640);
    EXPECT_EQ(b->camera.height, 480);
    EXPECT_EQ(b->camera.fx, c.camera.fx);
    EXPECT_EQ(b->camera.fy, c.camera.fy);
    EXPECT_EQ(b->camera.cx, c.camera.cx);
    EXPECT_EQ(b->camera.cy, c.camera.cy);
    EXPECT_EQ(b->camera.distortion, c.camera.distortion);
    EXPECT_EQ(b->depth_units_per_metre, 5000);
    EXPECT_EQ(b->imu_from_cam.has_value(), c.imu_from_cam.has_value());
    if (c.imu_from_cam) {
      EXPECT_EQ(b->imu_from_cam->rotation.coeffs(), c.imu_from_cam->rotation.coeffs());
      EXPECT_EQ(b->imu_from_cam->translation, c.imu_from_cam->translation);
      EXPECT_EQ(b->imu_noise->gyro_noise_density, 1e-4);
      EXPECT_EQ(b->imu_noise->gyro_random_walk, 2e-5);
      EXPECT_EQ(b->imu_noise->accel_noise_density, 3e-3);
      EXPECT_EQ(b->imu_noise->accel_random_walk, 4e-4);
    }
    EXPECT_EQ(b->camera_rate_hz, c.camera_rate_hz);
    EXPECT_EQ(b->imu_rate_hz, c.imu_rate_hz);
  }
}

TEST(CalibrationIo, HandWrittenYamlAndErrors) {
  const fs::path dir = ScratchDir();
  WriteText(dir / "c.yaml",
            "camera: {model: pinhole, width: 640, height: 480, fx: 525, fy: 525, cx: 319.5, cy: 239.5}\n");
  auto c = ReadCalibrationYaml(dir / "c.yaml");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->depth_units_per_metre, 5000);  // default
  EXPECT_FALSE(c->imu_from_cam.has_value());

  WriteText(dir / "missing.yaml",
            "camera:\n  model: pinhole\n  width: 640\n  height: 480\n  fx: 525\n  fy: 525\n  cx: 1\n");
  auto m = ReadCalibrationYaml(dir / "missing.yaml");
  EXPECT_ERROR_AT(m.status(), "missing.yaml", 0);
  EXPECT_NE(m.status().message().find("'cy'"), std::string::npos) << m.status().message();

  WriteText(dir / "bad.yaml", "camera:\n  model: pinhole\n  width: 640\n  height: 480\n  fx: abc\n");
  EXPECT_ERROR_AT(ReadCalibrationYaml(dir / "bad.yaml").status(), "bad.yaml", 5);
  WriteText(dir / "model.yaml", "camera:\n  model: fisheye62\n");
  EXPECT_ERROR_AT(ReadCalibrationYaml(dir / "model.yaml").status(), "model.yaml", 2);
  WriteText(dir / "syntax.yaml", "camera: [unclosed\n");
  EXPECT_ERROR_AT(ReadCalibrationYaml(dir / "syntax.yaml").status(), "syntax.yaml", 0);
  WriteText(dir / "focal.yaml",
            "camera: {model: pinhole, width: 640, height: 480, fx: -5, fy: 525, cx: 319.5, cy: 239.5}\n");
  EXPECT_ERROR_AT(ReadCalibrationYaml(dir / "focal.yaml").status(), "focal.yaml", 0);
  WriteText(dir / "quat.yaml",
            "camera: {model: pinhole, width: 6, height: 4, fx: 5, fy: 5, cx: 3, cy: 2}\n"
            "imu_from_cam:\n  rotation_xyzw: [0, 0, 0, 2]\n  translation: [0, 0, 0]\n");
  EXPECT_ERROR_AT(ReadCalibrationYaml(dir / "quat.yaml").status(), "quat.yaml", 3);

  // A failed write leaves no file.
  Calibration bad;
  EXPECT_FALSE(WriteCalibrationYaml(dir / "out" / "never.yaml", bad).ok());
  EXPECT_FALSE(fs::exists(dir / "out" / "never.yaml"));
}

// imu_time_offset_s (t_imu = t_cam + offset): written only when non-zero, so files without an
// offset stay as they were; read back exactly; out of [-1, 1] s or not a number is an error.
TEST(CalibrationIo, ImuTimeOffsetRoundTripAndErrors) {
  const fs::path dir = ScratchDir();
  Calibration c;
  c.camera = Camera::Pinhole(64, 48, 50, 50, 31.5, 23.5);
  ASSERT_TRUE(WriteCalibrationYaml(dir / "zero.yaml", c).ok());
  EXPECT_EQ(ReadFileToString(dir / "zero.yaml")->find("imu_time_offset_s"), std::string::npos);
  EXPECT_EQ(ReadCalibrationYaml(dir / "zero.yaml")->imu_time_offset_s, 0.0);
  c.imu_time_offset_s = -0.0123456789;
  ASSERT_TRUE(WriteCalibrationYaml(dir / "offset.yaml", c).ok());
  auto b = ReadCalibrationYaml(dir / "offset.yaml");
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  EXPECT_EQ(b->imu_time_offset_s, c.imu_time_offset_s);
  const std::string cam = "camera: {model: pinhole, width: 6, height: 4, fx: 5, fy: 5, cx: 3, cy: 2}\n";
  WriteText(dir / "far.yaml", cam + "imu_time_offset_s: 2.5\n");
  EXPECT_ERROR_AT(ReadCalibrationYaml(dir / "far.yaml").status(), "far.yaml", 2);
  WriteText(dir / "word.yaml", cam + "depth_units_per_metre: 1000\nimu_time_offset_s: soon\n");
  EXPECT_ERROR_AT(ReadCalibrationYaml(dir / "word.yaml").status(), "word.yaml", 3);
}

TEST(CalibrationIo, EurocStyleYamlErrors) {
  const fs::path dir = ScratchDir();
  const std::string good =
      "%YAML:1.0\nsensor_type: camera\nT_BS:\n  cols: 4\n  rows: 4\n  data: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, "
      "0, 1]\n"
      "rate_hz: 20\nresolution: [752, 480]\ncamera_model: pinhole\nintrinsics: [458.654, 457.296, 367.215, 248.375]\n"
      "distortion_model: equidistant\ndistortion_coefficients: [0.1, 0.2, 0.3, 0.4]\n";
  WriteText(dir / "ok.yaml", good);
  auto c = ReadEurocCameraYaml(dir / "ok.yaml");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->camera.model, CameraModel::kEquidistant);
  EXPECT_EQ(c->camera.distortion[3], 0.4);
  std::string short_k = good;
  short_k.replace(short_k.find("[458.654, "), 10, "[");
  WriteText(dir / "k.yaml", short_k);
  EXPECT_ERROR_AT(ReadEurocCameraYaml(dir / "k.yaml").status(), "k.yaml", 10);
  std::string scaled = good;
  scaled.replace(scaled.find("data: [1,"), 9, "data: [2,");
  WriteText(dir / "t.yaml", scaled);
  EXPECT_ERROR_AT(ReadEurocCameraYaml(dir / "t.yaml").status(), "t.yaml", 6);
  EXPECT_ERROR_AT(ReadEurocImuYaml(dir / "ok.yaml").status(), "ok.yaml", 2);  // sensor_type camera
}

TEST(ImuIo, CsvRoundTripIsExact) {
  const fs::path dir = ScratchDir();
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0, 1);
  ImuSamples samples;
  for (int i = 0; i < 100; ++i) {
    ImuSample s;
    s.t_ns = 1403715273262142976LL + i * 5000000LL + (i % 3);
    s.gyro_rad_s = Eigen::Vector3d(n(rng), n(rng), n(rng)) * 0.1;
    s.accel_m_s2 = Eigen::Vector3d(n(rng), n(rng), 9.81 + n(rng));
    samples.push_back(s);
  }
  ASSERT_TRUE(WriteImuCsv(dir / "imu.csv", samples).ok());
  auto back = ReadImuCsv(dir / "imu.csv");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->size(), samples.size());
  for (size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ((*back)[i].t_ns, samples[i].t_ns);
    EXPECT_EQ((*back)[i].gyro_rad_s, samples[i].gyro_rad_s);
    EXPECT_EQ((*back)[i].accel_m_s2, samples[i].accel_m_s2);
  }
  std::swap(samples[3], samples[4]);
  EXPECT_FALSE(WriteImuCsv(dir / "bad.csv", samples).ok());
  EXPECT_FALSE(fs::exists(dir / "bad.csv"));
}

TEST(ImuIo, BadRowsNameTheLine) {
  const fs::path dir = ScratchDir();
  const std::string h = "#timestamp [ns],w_x,w_y,w_z,a_x,a_y,a_z\n";
  WriteText(dir / "six.csv", h + "10,0,0,0,0,0,9.8\n20,0,0,0,0,9.8\n");
  EXPECT_ERROR_AT(ReadImuCsv(dir / "six.csv").status(), "six.csv", 3);
  WriteText(dir / "nan.csv", h + "10,0,0,nan,0,0,9.8\n");
  EXPECT_ERROR_AT(ReadImuCsv(dir / "nan.csv").status(), "nan.csv", 2);
  WriteText(dir / "dup.csv", h + "10,0,0,0,0,0,9.8\n10,0,0,0,0,0,9.8\n");
  EXPECT_ERROR_AT(ReadImuCsv(dir / "dup.csv").status(), "dup.csv", 3);
  WriteText(dir / "uns.csv", h + "10,0,0,0,0,0,9.8\n5,0,0,0,0,0,9.8\n");
  EXPECT_ERROR_AT(ReadImuCsv(dir / "uns.csv").status(), "uns.csv", 3);
  WriteText(dir / "dec.csv", h + "10.5,0,0,0,0,0,9.8\n");
  EXPECT_ERROR_AT(ReadImuCsv(dir / "dec.csv").status(), "dec.csv", 2);
}

}  // namespace
}  // namespace semslam::io
