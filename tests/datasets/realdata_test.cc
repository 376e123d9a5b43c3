// Every reader on the real folders in ../shared/data. Expectations come from the files
// themselves, parsed here independently (OpenCV for the raw PNG values, plain text parsing
// for poses and stamps), never from libs/io.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "fixture.h"
#include "semslam/datasets/dataset_ops.h"
#include "semslam/datasets/frame_source.h"
#include "test_paths.h"

namespace semslam {
namespace {

namespace fs = std::filesystem;
using datasets::OpenDataset;
using datasets::Severity;

fs::path Data(const std::string& name) { return semslam::testing::SharedDataDir() / name; }

std::vector<double> Numbers(const std::string& text) {
  std::vector<double> v;
  std::istringstream in(text);
  double x;
  while (in >> x) v.push_back(x);
  return v;
}

Eigen::Matrix4d Matrix16(const std::vector<double>& v, size_t offset = 0) {
  Eigen::Matrix4d m;
  for (int k = 0; k < 16; ++k) m(k / 4, k % 4) = v[offset + k];
  return m;
}

uint16_t RawDepth(const fs::path& p, int x, int y) {
  const cv::Mat d = cv::imread(p.string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(d.type(), CV_16UC1) << p;
  return d.at<uint16_t>(y, x);
}

void ExpectPoseNear(const Rigid3d& got, const Eigen::Matrix4d& want, double tol = 1e-6) {
  EXPECT_NEAR((got.translation - want.block<3, 1>(0, 3)).norm(), 0.0, tol);
  EXPECT_NEAR((got.rotation.toRotationMatrix() - want.topLeftCorner<3, 3>()).norm(), 0.0, 1e-4);
}

// A pixel with valid depth near the image centre (searching outwards).
cv::Point ValidPixel(const fs::path& depth_png) {
  const cv::Mat d = cv::imread(depth_png.string(), cv::IMREAD_UNCHANGED);
  for (int r = 0; r < 100; ++r)
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        const int x = d.cols / 2 + dx, y = d.rows / 2 + dy;
        const uint16_t v = d.at<uint16_t>(y, x);
        if (v != 0 && v != 65535) return {x, y};
      }
  return {d.cols / 2, d.rows / 2};
}

TEST(RealData, SevenScenesRedKitchen) {
  SEMSLAM_REQUIRE_PATH(Data("7scenes_redkitchen"));
  auto src = OpenDataset(Data("7scenes_redkitchen"));
  ASSERT_TRUE(src.ok()) << src.status().message();
  const auto& s = **src;
  EXPECT_EQ(s.layout(), "7scenes");
  ASSERT_EQ(s.size(), 600u);
  EXPECT_FALSE(s.depth_registered_to_color());
  EXPECT_DOUBLE_EQ(s.depth_units_per_metre(), 1000.0);
  // Frame N at N/30 s.
  EXPECT_EQ(s.stamp(0), 0);
  EXPECT_EQ(s.stamp(3), 100000000);
  EXPECT_EQ(s.stamp(599), (599LL * 1000000000LL + 15) / 30);
  EXPECT_EQ(s.frame_name(12), "frame-000012");
  const std::vector<double> k =
      Numbers(semslam::testing::ReadText(Data("7scenes_redkitchen") / "camera-intrinsics.txt"));
  ASSERT_EQ(k.size(), 9u);
  EXPECT_DOUBLE_EQ(s.camera().fx, k[0]);
  EXPECT_DOUBLE_EQ(s.camera().fy, k[4]);
  EXPECT_DOUBLE_EQ(s.camera().cx, k[2]);
  EXPECT_DOUBLE_EQ(s.camera().cy, k[5]);
  EXPECT_EQ(s.camera().width, 640);
  EXPECT_EQ(s.camera().height, 480);

  const fs::path dpng = Data("7scenes_redkitchen") / "frame-000100.depth.png";
  const cv::Point px = ValidPixel(dpng);
  auto f = s.Read(100);
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_FLOAT_EQ(f->depth.at(px.x, px.y), RawDepth(dpng, px.x, px.y) / 1000.0f);
  // 65535 and 0 are invalid.
  const cv::Mat raw = cv::imread(dpng.string(), cv::IMREAD_UNCHANGED);
  for (int y = 0; y < raw.rows; y += 7)
    for (int x = 0; x < raw.cols; x += 7) {
      const uint16_t v = raw.at<uint16_t>(y, x);
      if (v == 0 || v == 65535) {
        EXPECT_EQ(f->depth.at(x, y), 0.0f);
      }
    }
  const cv::Mat bgr = cv::imread((Data("7scenes_redkitchen") / "frame-000100.color.jpg").string(), cv::IMREAD_COLOR);
  EXPECT_EQ(f->color.at(10, 20, 0), bgr.at<cv::Vec3b>(20, 10)[2]);
  EXPECT_EQ(f->color.at(10, 20, 2), bgr.at<cv::Vec3b>(20, 10)[0]);

  ASSERT_TRUE(s.ground_truth().has_value());
  EXPECT_EQ(s.ground_truth()->size(), 600u);
  const Eigen::Matrix4d m0 =
      Matrix16(Numbers(semslam::testing::ReadText(Data("7scenes_redkitchen") / "frame-000000.pose.txt")));
  auto f0 = s.Read(0, datasets::ReadOptions{false, false, false, false});
  ASSERT_TRUE(f0.ok() && f0->gt_world_from_cam.has_value());
  ExpectPoseNear(*f0->gt_world_from_cam, m0);
}

TEST(RealData, Sun3dStudyroom3DMatch) {
  SEMSLAM_REQUIRE_PATH(Data("sun3d_studyroom_5frames"));
  auto src = OpenDataset(Data("sun3d_studyroom_5frames"));
  ASSERT_TRUE(src.ok()) << src.status().message();
  const auto& s = **src;
  EXPECT_EQ(s.layout(), "3dmatch");
  EXPECT_TRUE(s.depth_registered_to_color());
  ASSERT_EQ(s.size(), 5u);
  const int64_t nums[] = {0, 1, 2, 116, 422};
  for (size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(s.stamp(i), (nums[i] * 1000000000LL + 15) / 30) << i;
    char name[32];
    std::snprintf(name, sizeof(name), "frame-%06lld", static_cast<long long>(nums[i]));
    EXPECT_EQ(s.frame_name(i), name);
  }
  EXPECT_DOUBLE_EQ(s.camera().fx, 570.342205);
  EXPECT_DOUBLE_EQ(s.camera().cx, 320.0);
  const fs::path seq = Data("sun3d_studyroom_5frames") / "seq-01";
  const cv::Point px = ValidPixel(seq / "frame-000116.depth.png");
  auto f = s.Read(3);
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_FLOAT_EQ(f->depth.at(px.x, px.y), RawDepth(seq / "frame-000116.depth.png", px.x, px.y) / 1000.0f);
  ASSERT_TRUE(f->gt_world_from_cam.has_value());
  ExpectPoseNear(*f->gt_world_from_cam, Matrix16(Numbers(semslam::testing::ReadText(seq / "frame-000116.pose.txt"))));
  auto f0 = s.Read(0);
  ASSERT_TRUE(f0.ok());
  ExpectPoseNear(*f0->gt_world_from_cam, Matrix16(Numbers(semslam::testing::ReadText(seq / "frame-000000.pose.txt"))));
}

TEST(RealData, ReplicaOffice0) {
  SEMSLAM_REQUIRE_PATH(Data("replica_office0"));
  auto src = OpenDataset(Data("replica_office0"));
  ASSERT_TRUE(src.ok()) << src.status().message();
  const auto& s = **src;
  EXPECT_EQ(s.layout(), "replica");
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(s.stamp(3), 100000000);
  EXPECT_EQ(s.frame_name(2), "frame000002");
  EXPECT_EQ(s.camera().width, 1200);
  EXPECT_EQ(s.camera().height, 680);
  EXPECT_DOUBLE_EQ(s.camera().fx, 600.0);
  EXPECT_DOUBLE_EQ(s.camera().cx, 599.5);
  EXPECT_DOUBLE_EQ(s.camera().cy, 339.5);
  EXPECT_DOUBLE_EQ(s.depth_units_per_metre(), 6553.5);
  const fs::path res = Data("replica_office0") / "office0" / "results";
  const cv::Point px = ValidPixel(res / "depth000001.png");
  auto f = s.Read(1);
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_FLOAT_EQ(f->depth.at(px.x, px.y), static_cast<float>(RawDepth(res / "depth000001.png", px.x, px.y) / 6553.5));
  ASSERT_TRUE(s.ground_truth().has_value());
  EXPECT_EQ(s.ground_truth()->size(), 2000u);
  std::ifstream traj(Data("replica_office0") / "office0" / "traj.txt");
  std::string l0, l1;
  std::getline(traj, l0);
  std::getline(traj, l1);
  auto f0 = s.Read(0);
  ASSERT_TRUE(f0.ok() && f0->gt_world_from_cam);
  ExpectPoseNear(*f0->gt_world_from_cam, Matrix16(Numbers(l0)));
  ExpectPoseNear(*f->gt_world_from_cam, Matrix16(Numbers(l1)));
}

TEST(RealData, IclNuimLivingRoomFyConverted) {
  SEMSLAM_REQUIRE_PATH(Data("icl_nuim_livingroom_5frames"));
  const fs::path root = Data("icl_nuim_livingroom_5frames");
  auto src = OpenDataset(root);
  ASSERT_TRUE(src.ok()) << src.status().message();
  const auto& s = **src;
  EXPECT_EQ(s.layout(), "icl_nuim");
  ASSERT_EQ(s.size(), 5u);
  for (size_t i = 0; i < 5; ++i) EXPECT_EQ(s.stamp(i), static_cast<int64_t>(i + 1) * 1000000000LL);
  EXPECT_EQ(s.frame_name(0), "1");
  EXPECT_DOUBLE_EQ(s.camera().fx, 481.2);
  EXPECT_DOUBLE_EQ(s.camera().fy, 480.0);  // ICL's -480 converted
  EXPECT_DOUBLE_EQ(s.camera().cx, 319.5);
  EXPECT_DOUBLE_EQ(s.camera().cy, 239.5);
  EXPECT_EQ(s.camera().width, 640);
  const cv::Point px(100, 50);
  auto f = s.Read(0);
  ASSERT_TRUE(f.ok()) << f.status().message();
  const uint16_t raw = RawDepth(root / "depth" / "1.png", px.x, px.y);
  EXPECT_FLOAT_EQ(f->depth.at(px.x, px.y), raw / 5000.0f);

  // The book's convention: p_world = T * ((u-cx) z/fx, (v-cy) z/(-480), z) with T from the GT
  // line. Ours must give the same point with world y mirrored.
  std::ifstream gt(root / "livingRoom.gt.freiburg");
  std::string line;
  std::getline(gt, line);
  const std::vector<double> v = Numbers(line);  // t tx ty tz qx qy qz qw
  ASSERT_EQ(v.size(), 8u);
  const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
  const Eigen::Vector3d t(v[1], v[2], v[3]);
  const double z = raw / 5000.0;
  const Eigen::Vector3d p_book((px.x - 319.5) * z / 481.2, (px.y - 239.5) * z / -480.0, z);
  const Eigen::Vector3d w_book = q.normalized() * p_book + t;
  ASSERT_TRUE(f->gt_world_from_cam.has_value());
  auto p_cam = s.camera().Backproject(Eigen::Vector2d(px.x, px.y), f->depth.at(px.x, px.y));
  ASSERT_TRUE(p_cam.has_value());
  const Eigen::Vector3d w_ours = *f->gt_world_from_cam * *p_cam;
  EXPECT_NEAR(w_ours.x(), w_book.x(), 1e-5);
  EXPECT_NEAR(w_ours.y(), -w_book.y(), 1e-5);
  EXPECT_NEAR(w_ours.z(), w_book.z(), 1e-5);
  EXPECT_NEAR(f->gt_world_from_cam->rotation.toRotationMatrix().determinant(), 1.0, 1e-9);
}

TEST(RealData, EurocV101Micro) {
  SEMSLAM_REQUIRE_PATH(Data("euroc_v1_01_micro"));
  const fs::path root = Data("euroc_v1_01_micro");
  auto src = OpenDataset(root);
  ASSERT_TRUE(src.ok()) << src.status().message();
  const auto& s = **src;
  EXPECT_EQ(s.layout(), "euroc");
  ASSERT_EQ(s.size(), 95u);
  EXPECT_FALSE(s.has_depth());
  EXPECT_EQ(s.stamp(0), 1403715273262142976LL);
  EXPECT_EQ(s.stamp(94), 1403715277962142976LL);
  EXPECT_EQ(s.frame_name(0), "1403715273262142976");
  EXPECT_EQ(s.camera().model, CameraModel::kRadTan);
  EXPECT_EQ(s.camera().width, 752);
  EXPECT_EQ(s.camera().height, 480);
  EXPECT_DOUBLE_EQ(s.camera().fx, 458.654);
  EXPECT_DOUBLE_EQ(s.camera().fy, 457.296);
  EXPECT_DOUBLE_EQ(s.camera().cx, 367.215);
  EXPECT_DOUBLE_EQ(s.camera().cy, 248.375);
  EXPECT_DOUBLE_EQ(s.camera().distortion[0], -0.28340811);
  EXPECT_DOUBLE_EQ(s.camera().distortion[3], 1.76187114e-05);

  auto f = s.Read(0);
  ASSERT_TRUE(f.ok()) << f.status().message();
  const cv::Mat g = cv::imread((root / "mav0/cam0/data/1403715273262142976.png").string(), cv::IMREAD_GRAYSCALE);
  EXPECT_EQ(f->gray.at(300, 200), g.at<uint8_t>(200, 300));

  // IMU: every row of imu0/data.csv; samples between frames.
  std::ifstream imu(root / "mav0/imu0/data.csv");
  std::string line;
  std::vector<int64_t> imu_t;
  while (std::getline(imu, line))
    if (!line.empty() && line[0] != '#') imu_t.push_back(std::stoll(line.substr(0, line.find(','))));
  EXPECT_EQ(s.imu().size(), imu_t.size());
  auto f10 = s.Read(10);
  ASSERT_TRUE(f10.ok());
  size_t want = 0;
  for (int64_t t : imu_t) want += (t > s.stamp(9) && t <= s.stamp(10)) ? 1 : 0;
  EXPECT_EQ(f10->imu.size(), want);
  EXPECT_GE(want, 9u);  // 200 Hz IMU, 20 Hz camera
  for (const auto& x : f10->imu) EXPECT_TRUE(x.t_ns > s.stamp(9) && x.t_ns <= s.stamp(10));

  // GT: world_from_imu (open_vins CSV row at the first camera stamp) * T_BS of cam0.
  std::ifstream gt(root / "groundtruth_open_vins/V1_01_easy.csv");
  std::getline(gt, line);  // header
  std::getline(gt, line);
  std::vector<double> row;
  for (auto& c : line) c = c == ',' ? ' ' : c;
  row = Numbers(line);
  ASSERT_GE(row.size(), 8u);
  ASSERT_EQ(static_cast<int64_t>(std::stoll(line.substr(0, line.find(' ')))), s.stamp(0));
  const std::string yaml = semslam::testing::ReadText(root / "mav0/cam0/sensor.yaml");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(yaml, m, std::regex("data:\\s*\\[([^\\]]*)\\]")));
  std::string data = m[1].str();
  for (auto& c : data) c = c == ',' ? ' ' : c;
  const Eigen::Matrix4d body_from_cam = Matrix16(Numbers(data));
  Eigen::Matrix4d world_from_imu = Eigen::Matrix4d::Identity();
  world_from_imu.topLeftCorner<3, 3>() =
      Eigen::Quaterniond(row[4], row[5], row[6], row[7]).normalized().toRotationMatrix();
  world_from_imu.block<3, 1>(0, 3) = Eigen::Vector3d(row[1], row[2], row[3]);
  ASSERT_TRUE(f->gt_world_from_cam.has_value());
  ExpectPoseNear(*f->gt_world_from_cam, world_from_imu * body_from_cam, 1e-6);
  ASSERT_TRUE(s.imu_from_cam().has_value());
  EXPECT_NEAR((s.imu_from_cam()->ToMatrix() - body_from_cam).norm(), 0.0, 1e-4);  // imu0 T_BS = I
  // GT covers every frame (77 exact rows, the rest interpolated).
  for (size_t i = 0; i < s.size(); ++i)
    EXPECT_TRUE(s.Read(i, datasets::ReadOptions{false, false, false, false})->gt_world_from_cam) << i;
}

TEST(RealData, RedwoodFormatSamples) {
  SEMSLAM_REQUIRE_PATH(Data("format_samples"));
  const fs::path root = Data("format_samples");
  auto src = OpenDataset(root);
  ASSERT_TRUE(src.ok()) << src.status().message();
  const auto& s = **src;
  EXPECT_EQ(s.layout(), "redwood");
  ASSERT_EQ(s.size(), 5u);
  EXPECT_EQ(s.stamp(4), (4LL * 1000000000LL + 15) / 30);
  EXPECT_EQ(s.frame_name(0), "00000");
  EXPECT_DOUBLE_EQ(s.camera().fx, 525.0);
  EXPECT_DOUBLE_EQ(s.camera().cx, 319.5);
  EXPECT_DOUBLE_EQ(s.camera().cy, 239.5);
  EXPECT_EQ(s.camera().width, 640);
  const fs::path d2 = root / "RGBD/depth/00002.png";
  const cv::Point px = ValidPixel(d2);
  auto f = s.Read(2);
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_FLOAT_EQ(f->depth.at(px.x, px.y), RawDepth(d2, px.x, px.y) / 1000.0f);
  // Trajectory: trajectory.log (the *traj* .log), first block = frame 0.
  std::ifstream log(root / "RGBD/trajectory.log");
  std::string line, all;
  std::getline(log, line);
  for (int r = 0; r < 4 && std::getline(log, line); ++r) all += line + " ";
  auto f0 = s.Read(0);
  ASSERT_TRUE(f0.ok() && f0->gt_world_from_cam);
  ExpectPoseNear(*f0->gt_world_from_cam, Matrix16(Numbers(all)));
}

TEST(RealData, SummaryOfEachFolder) {
  SEMSLAM_REQUIRE_PATH(semslam::testing::SharedDataDir());
  struct Case {
    const char* folder;
    const char* layout;
    size_t frames;
  };
  for (const Case& c : {Case{"7scenes_redkitchen", "7scenes", 600}, Case{"euroc_v1_01_micro", "euroc", 95},
                        Case{"replica_office0", "replica", 4}, Case{"sun3d_studyroom_5frames", "3dmatch", 5},
                        Case{"icl_nuim_livingroom_5frames", "icl_nuim", 5}, Case{"format_samples", "redwood", 5}}) {
    if (!fs::exists(Data(c.folder))) continue;
    auto src = OpenDataset(Data(c.folder));
    ASSERT_TRUE(src.ok()) << c.folder << ": " << src.status().message();
    auto sum = datasets::SummarizeDataset(**src);
    ASSERT_TRUE(sum.ok());
    EXPECT_EQ(sum->layout, c.layout);
    EXPECT_EQ(sum->frames, c.frames);
    EXPECT_FALSE(sum->has_errors()) << c.folder;
    EXPECT_DOUBLE_EQ(sum->gt_coverage, 1.0) << c.folder;
    if (sum->has_depth) {
      EXPECT_GT(sum->depth_median_m, 0.3) << c.folder;
      EXPECT_LT(sum->depth_median_m, 6.0) << c.folder;
    }
  }
}

// The dataset properties stages read through FrameSource instead of each other's files.
TEST(RealData, DatasetPropertiesPerReader) {
  SEMSLAM_REQUIRE_PATH(Data("7scenes_redkitchen") / "gravity-direction.txt");
  SEMSLAM_REQUIRE_PATH(Data("euroc_v1_01_micro"));
  auto kitchen = OpenDataset(Data("7scenes_redkitchen"));
  ASSERT_TRUE(kitchen.ok()) << kitchen.status().message();
  std::ifstream gravity_file(Data("7scenes_redkitchen") / "gravity-direction.txt");
  Eigen::Vector3d g;
  ASSERT_TRUE(static_cast<bool>(gravity_file >> g[0] >> g[1] >> g[2]));
  ASSERT_TRUE((*kitchen)->gravity_world().has_value());
  EXPECT_EQ(*(*kitchen)->gravity_world(), g);
  EXPECT_FALSE((*kitchen)->has_imu());
  EXPECT_FALSE((*kitchen)->imu_from_cam().has_value());
  EXPECT_FALSE((*kitchen)->depth_noise_free());

  auto euroc = OpenDataset(Data("euroc_v1_01_micro"));
  ASSERT_TRUE(euroc.ok()) << euroc.status().message();
  EXPECT_TRUE((*euroc)->has_imu());
  ASSERT_TRUE((*euroc)->imu_from_cam().has_value());
  // cam0 sits ~7 cm from the IMU on the VI-sensor.
  EXPECT_GT((*euroc)->imu_from_cam()->translation.norm(), 0.03);
  EXPECT_LT((*euroc)->imu_from_cam()->translation.norm(), 0.2);
  ASSERT_TRUE((*euroc)->gravity_world().has_value());
  EXPECT_DOUBLE_EQ((*euroc)->gravity_world()->z(), -9.81);
  EXPECT_FALSE((*euroc)->depth_noise_free());
}

// ReadGroundTruth (no frame decoded) gives exactly OpenDataset's ground_truth() for every layout
// of the shared data that has one.
TEST(RealData, ReadGroundTruthEqualsTheOpenedDatasets) {
  const std::vector<std::string> names = {"7scenes_redkitchen", "euroc_v1_01_micro", "icl_nuim_livingroom_5frames",
                                          "replica_office0", "sun3d_studyroom_5frames"};
  size_t checked = 0;
  for (const auto& name : names) {
    const fs::path dir = Data(name);
    if (!fs::exists(dir)) continue;
    auto source = OpenDataset(dir);
    ASSERT_TRUE(source.ok()) << name << ": " << source.status().message();
    const auto& gt = (*source)->ground_truth();
    if (!gt || gt->empty()) {
      EXPECT_FALSE(datasets::ReadGroundTruth(dir).ok()) << name;
      continue;
    }
    auto read = datasets::ReadGroundTruth(dir);
    ASSERT_TRUE(read.ok()) << name << ": " << read.status().message();
    ASSERT_EQ(read->size(), gt->size()) << name;
    for (size_t i = 0; i < gt->size(); ++i) {
      EXPECT_EQ(read->stamp(i), gt->stamp(i)) << name << " pose " << i;
      EXPECT_EQ(read->pose(i).translation, gt->pose(i).translation) << name << " pose " << i;
      EXPECT_EQ(read->pose(i).rotation.coeffs(), gt->pose(i).rotation.coeffs()) << name << " pose " << i;
    }
    ++checked;
  }
  if (checked == 0) GTEST_SKIP() << "real data not available under " << semslam::testing::SharedDataDir().string();
}

}  // namespace
}  // namespace semslam
