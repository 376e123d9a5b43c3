// Real-data tests for PLY, EuRoC calibration and IMU files (label realdata; skipped when absent).
#include <cstring>
#include <fstream>

#include <gtest/gtest.h>

#include "semslam/core/file_util.h"
#include "semslam/core/so3.h"
#include "semslam/io/calibration_io.h"
#include "semslam/io/imu_io.h"
#include "semslam/io/ply.h"
#include "test_paths.h"

namespace semslam::io {
namespace {
namespace fs = std::filesystem;
using semslam::testing::SharedDataDir;

void ExpectSame(const Mesh& a, const Mesh& b) {
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(a.colors, b.colors);
  EXPECT_EQ(a.faces, b.faces);
  EXPECT_EQ(a.normals, b.normals);
}

TEST(PlyRealData, ReplicaOfficeMesh) {
  const fs::path p = semslam::testing::SharedDataDir() / "replica_office0/office0_mesh.ply";
  SEMSLAM_REQUIRE_PATH(p);
  auto m = ReadPly(p);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  // Independent check: header counts and the first vertex read by hand (x y z float, rgba uchar).
  const std::string data = *ReadFileToString(p);
  const size_t body = data.find("end_header\n") + 11;
  auto count_of = [&](const std::string& el) {
    const size_t at = data.find("element " + el + " ");
    return std::stoul(data.substr(at + 9 + el.size(), 20));
  };
  EXPECT_EQ(m->num_vertices(), count_of("vertex"));
  float xyz[3];
  std::memcpy(xyz, data.data() + body, 12);
  EXPECT_EQ(m->vertices[0], Eigen::Vector3f(xyz[0], xyz[1], xyz[2]));
  ASSERT_TRUE(m->has_colors());
  EXPECT_EQ(m->colors[0][0], static_cast<uint8_t>(data[body + 12]));
  EXPECT_EQ(m->colors[0][2], static_cast<uint8_t>(data[body + 14]));
  // Every face is a list of n >= 3 indices; fans give n - 2 triangles each.
  size_t pos = body + count_of("vertex") * 16, triangles = 0;
  const size_t num_faces = count_of("face");
  for (size_t f = 0; f < num_faces; ++f) {
    const size_t n = static_cast<uint8_t>(data[pos]);
    triangles += n - 2;
    pos += 1 + 4 * n;
  }
  EXPECT_EQ(pos, data.size());
  EXPECT_EQ(m->num_faces(), triangles);
  EXPECT_TRUE(m->Validate().ok());
  // And it survives our own round trip.
  const fs::path out = semslam::testing::ScratchDir() / "office0.ply";
  ASSERT_TRUE(WritePly(out, *m).ok());
  auto back = ReadPly(out);
  ASSERT_TRUE(back.ok());
  ExpectSame(*m, *back);
}

TEST(EurocRealData, Cam0AndImu0SensorYaml) {
  const fs::path mav = SharedDataDir() / "euroc_v1_01_micro/mav0";
  SEMSLAM_REQUIRE_PATH(mav);
  auto cam = ReadEurocCameraYaml(mav / "cam0/sensor.yaml");
  ASSERT_TRUE(cam.ok()) << cam.status().ToString();
  // Values as printed in the file.
  EXPECT_EQ(cam->camera.model, CameraModel::kRadTan);
  EXPECT_EQ(cam->camera.width, 752);
  EXPECT_EQ(cam->camera.height, 480);
  EXPECT_EQ(cam->camera.fx, 458.654);
  EXPECT_EQ(cam->camera.fy, 457.296);
  EXPECT_EQ(cam->camera.cx, 367.215);
  EXPECT_EQ(cam->camera.cy, 248.375);
  EXPECT_EQ(cam->camera.distortion, (std::array<double, 5>{-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05, 0.0}));
  EXPECT_EQ(cam->rate_hz, 20);
  EXPECT_NEAR(cam->body_from_cam.translation.x(), -0.0216401454975, 1e-15);
  EXPECT_NEAR(cam->body_from_cam.translation.y(), -0.064676986768, 1e-15);
  EXPECT_NEAR(cam->body_from_cam.translation.z(), 0.00981073058949, 1e-15);
  const Eigen::Matrix3d r = cam->body_from_cam.rotation.toRotationMatrix();
  EXPECT_NEAR(r(0, 1), -0.999880929698, 1e-6);
  EXPECT_NEAR(r(1, 0), 0.999557249008, 1e-6);
  EXPECT_NEAR(r(2, 2), 0.999660727178, 1e-6);

  auto imu = ReadEurocImuYaml(mav / "imu0/sensor.yaml");
  ASSERT_TRUE(imu.ok()) << imu.status().ToString();
  EXPECT_EQ(imu->rate_hz, 200);
  EXPECT_EQ(imu->noise.gyro_noise_density, 1.6968e-04);
  EXPECT_EQ(imu->noise.gyro_random_walk, 1.9393e-05);
  EXPECT_EQ(imu->noise.accel_noise_density, 2.0000e-3);
  EXPECT_EQ(imu->noise.accel_random_walk, 3.0000e-3);
  EXPECT_EQ(imu->body_from_imu.translation, Eigen::Vector3d::Zero());
  EXPECT_LT(RotationAngle(imu->body_from_imu.rotation), 1e-15);
}

TEST(EurocRealData, Imu0DataCsv) {
  const fs::path p = SharedDataDir() / "euroc_v1_01_micro/mav0/imu0/data.csv";
  SEMSLAM_REQUIRE_PATH(p);
  auto s = ReadImuCsv(p);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  std::ifstream in(p);
  std::string line, first;
  size_t rows = 0;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#' && rows++ == 0) first = line;
  EXPECT_EQ(s->size(), rows);
  EXPECT_EQ(std::to_string(s->front().t_ns), first.substr(0, first.find(',')));
  EXPECT_EQ(s->front().t_ns, 1403715273262142976LL);
  EXPECT_EQ(s->front().accel_m_s2.x(), 9.0874956666666655);
}

}  // namespace
}  // namespace semslam::io
