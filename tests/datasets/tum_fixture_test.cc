// TUM-layout reader and load diagnostics on tiny generated datasets (no real data needed).
#include <array>
#include <cmath>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "fixture.h"
#include "semslam/datasets/frame_source.h"
#include "test_paths.h"

namespace semslam {
namespace {

namespace fs = std::filesystem;
using datasets::OpenDataset;
using datasets::OpenOptions;
using datasets::Severity;
using testing::HasDiagnostic;
using testing::TumFixture;


int64_t Ns(const std::string& seconds_text) { return *ParseSecondsToNs(seconds_text); }

TEST(TumLayout, ReadsFramesStampsDepthAndInterpolatedGroundTruth) {
  TumFixture fx;
  fx.dir = testing::ScratchDir() / "seq";
  fx.Write();
  auto src = OpenDataset(fx.dir);
  ASSERT_TRUE(src.ok()) << src.status().message();
  const auto& s = **src;
  EXPECT_EQ(s.layout(), "tum");
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(s.camera().width, fx.w);
  EXPECT_EQ(s.camera().height, fx.h);
  // No calibration file and no freiburgN in the name: ROS defaults, with a warning.
  EXPECT_DOUBLE_EQ(s.camera().fx, 525.0);
  EXPECT_TRUE(HasDiagnostic(s, "camera_defaulted", Severity::kWarning));
  EXPECT_DOUBLE_EQ(s.depth_units_per_metre(), 5000.0);
  for (size_t i = 0; i < 4; ++i) {
    const std::string t = testing::Sec(fx.t0 + i / 30.0);
    EXPECT_EQ(s.stamp(i), Ns(t));
    EXPECT_EQ(s.frame_name(i), t);
  }
  auto f = s.Read(1);
  ASSERT_TRUE(f.ok()) << f.status().message();
  // Depth (x=3, y=2) of frame 1 is raw 5000 + 100 + 3 + 4 = 5107 -> 1.0214 m; (0,0) invalid.
  EXPECT_FLOAT_EQ(f->depth.at(3, 2), 5107.0f / 5000.0f);
  EXPECT_EQ(f->depth.at(0, 0), 0.0f);
  // Colour (x=5, y=2) of frame 1 is RGB (6, 3, 1).
  EXPECT_EQ(f->color.at(5, 2, 0), 6);
  EXPECT_EQ(f->color.at(5, 2, 1), 3);
  EXPECT_EQ(f->color.at(5, 2, 2), 1);
  // GT is x = t - t0 at 100 Hz: the frame's pose is interpolated at its stamp.
  for (size_t i = 0; i < 4; ++i) {
    auto g = s.Read(i, datasets::ReadOptions{false, false, false, false});
    ASSERT_TRUE(g.ok());
    ASSERT_TRUE(g->gt_world_from_cam.has_value()) << i;
    EXPECT_NEAR(g->gt_world_from_cam->translation.x(), fx.rgb_t[i] - fx.t0, 1e-6) << i;
    EXPECT_NEAR(g->gt_world_from_cam->rotation.angularDistance(Eigen::Quaterniond::Identity()), 0.0, 1e-9);
  }
  ASSERT_TRUE(s.ground_truth().has_value());
  EXPECT_EQ(s.ground_truth()->size(), 111u);
  EXPECT_FALSE(HasDiagnostic(s, "gt_partial_coverage", Severity::kWarning));
}

TEST(TumLayout, FreiburgIntrinsicsFromTheFolderName) {
  TumFixture fx;
  fx.dir = testing::ScratchDir() / "rgbd_dataset_freiburg2_xyz";
  fx.Write();
  auto src = OpenDataset(fx.dir);
  ASSERT_TRUE(src.ok()) << src.status().message();
  EXPECT_DOUBLE_EQ((*src)->camera().fx, 520.9);
  EXPECT_DOUBLE_EQ((*src)->camera().fy, 521.0);
  EXPECT_DOUBLE_EQ((*src)->camera().cx, 325.1);
  EXPECT_DOUBLE_EQ((*src)->camera().cy, 249.7);
  // TUM's published d0..d4 = k1 k2 p1 p2 k3 of the freiburg2 Kinect.
  EXPECT_EQ((*src)->camera().model, CameraModel::kRadTan);
  EXPECT_EQ((*src)->camera().distortion, (std::array<double, 5>{0.231222, -0.784899, -0.003257, -0.000105, 0.917205}));
  EXPECT_TRUE(HasDiagnostic(**src, "camera_from_name", Severity::kInfo));
}

TEST(TumLayout, Freiburg3IntrinsicsArePinhole) {
  TumFixture fx;
  fx.dir = testing::ScratchDir() / "rgbd_dataset_freiburg3_long_office_household";
  fx.Write();
  auto src = OpenDataset(fx.dir);
  ASSERT_TRUE(src.ok()) << src.status().message();
  EXPECT_DOUBLE_EQ((*src)->camera().fx, 535.4);
  EXPECT_EQ((*src)->camera().model, CameraModel::kPinhole);
  EXPECT_FALSE((*src)->camera().HasDistortion());
}

TEST(TumLayout, UnpackedArchiveWrapperFolderIsEntered) {
  TumFixture fx;
  const fs::path wrapper = testing::ScratchDir() / "tum_fr1_xyz";
  fx.dir = wrapper / "rgbd_dataset_freiburg1_xyz";
  fx.Write();
  fs::create_directories(wrapper / ".downloads");
  auto src = OpenDataset(wrapper);
  ASSERT_TRUE(src.ok()) << src.status().message();
  EXPECT_EQ((*src)->root(), fx.dir);
  EXPECT_EQ((*src)->size(), 4u);
  EXPECT_DOUBLE_EQ((*src)->camera().fx, 517.3);  // freiburg1 from the inner folder's name
}

TEST(TumLayout, DepthOffsetAndNonOverlappingStreams) {
  TumFixture fx;
  fx.dir = testing::ScratchDir() / "seq";
  fx.depth_shift = 0.5;  // depth stream 0.5 s late: no overlap with colour
  fx.Write();
  auto bad = OpenDataset(fx.dir, testing::LenientOpenOptions());
  ASSERT_TRUE(bad.ok());
  EXPECT_TRUE(HasDiagnostic(**bad, "rgb_depth_no_overlap", Severity::kError)) << testing::AllDiagnostics(**bad);
  auto strict = OpenDataset(fx.dir);
  ASSERT_FALSE(strict.ok());
  EXPECT_NE(strict.status().message().find("do not overlap"), std::string::npos) << strict.status().message();

  OpenOptions o;
  o.time_offset_s = -0.5;
  auto ok = OpenDataset(fx.dir, o);
  ASSERT_TRUE(ok.ok()) << ok.status().message();
  ASSERT_EQ((*ok)->size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    auto f = (*ok)->Read(i);
    ASSERT_TRUE(f.ok());
    EXPECT_FLOAT_EQ(f->depth.at(1, 0), (5000.0f + 100.0f * i + 1.0f) / 5000.0f) << "frame " << i << " paired wrongly";
  }
}

TEST(TumLayout, MaxTimeDiffLeavesOutUnmatchedFramesWithAWarning) {
  TumFixture fx;
  fx.dir = testing::ScratchDir() / "seq";
  fx.depth_shift = 0.012;
  fx.Write();
  OpenOptions o;
  o.max_time_diff_s = 0.01;
  auto none = OpenDataset(fx.dir, testing::LenientOpenOptions());
  ASSERT_TRUE(none.ok());
  EXPECT_EQ((*none)->size(), 4u);  // 0.012 <= default 0.02
  o.fail_on_error_diagnostics = false;
  auto tight = OpenDataset(fx.dir, o);
  ASSERT_TRUE(tight.ok());
  EXPECT_EQ((*tight)->size(), 0u);
  EXPECT_TRUE(HasDiagnostic(**tight, "association_partial", Severity::kError));

  // One depth line removed: 3 of 4 frames, a warning that names the count.
  std::string depth = testing::ReadText(fx.dir / "depth.txt");
  const size_t pos = depth.find(testing::Sec(fx.depth_t[2]));
  depth.erase(pos, depth.find('\n', pos) - pos + 1);
  testing::WriteText(fx.dir / "depth.txt", depth);
  auto partial = OpenDataset(fx.dir);
  ASSERT_TRUE(partial.ok()) << partial.status().message();
  EXPECT_EQ((*partial)->size(), 3u);
  const auto* d = testing::FindDiagnostic(**partial, "association_partial");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->severity, Severity::kWarning);
  EXPECT_NE(d->message.find("1 of 4"), std::string::npos) << d->message;
}

TEST(TumLayout, AccelerometerSamplesAttachedBetweenFrames) {
  TumFixture fx;
  fx.dir = testing::ScratchDir() / "seq";
  fx.Write();
  std::string acc = "# accelerometer data\n# timestamp ax ay az\n";
  for (int k = 0; k <= 20; ++k) acc += testing::Sec(99.95 + 0.01 * k) + " 0.1 " + std::to_string(k) + " -9.8\n";
  testing::WriteText(fx.dir / "accelerometer.txt", acc);
  auto src = OpenDataset(fx.dir);
  ASSERT_TRUE(src.ok()) << src.status().message();
  const auto& s = **src;
  ASSERT_EQ(s.imu().size(), 21u);
  EXPECT_FALSE(s.imu_has_gyro());
  // Frame 0 (t=100.0) gets 99.95..100.00 (6 samples); frame 1 (100.033333) gets 100.01..100.03.
  auto f0 = s.Read(0), f1 = s.Read(1);
  ASSERT_TRUE(f0.ok() && f1.ok());
  ASSERT_EQ(f0->imu.size(), 6u);
  ASSERT_EQ(f1->imu.size(), 3u);
  EXPECT_EQ(f1->imu.front().t_ns, Ns("100.010000"));
  EXPECT_DOUBLE_EQ(f1->imu.front().accel_m_s2.y(), 6.0);
  EXPECT_DOUBLE_EQ(f1->imu.front().accel_m_s2.z(), -9.8);
  // Every sample up to the last frame is attached exactly once.
  size_t total = 0;
  for (size_t i = 0; i < s.size(); ++i) total += s.Read(i)->imu.size();
  EXPECT_EQ(total, 6u + 3u + 3u + 4u);  // up to 100.100000 inclusive
}

// A plain imu.txt ("timestamp gx gy gz ax ay az", docs/formats.md) in a TUM folder.
std::string PlainImuTxt(int n) {
  std::string imu = "# timestamp gx gy gz ax ay az\n";
  for (int k = 0; k < n; ++k)
    imu += testing::Sec(99.95 + 0.005 * k) + " 0.01 -0.02 " + std::to_string(0.001 * k) + " 0.1 -9.81 0.25\n";
  return imu;
}

TEST(TumLayout, PlainImuTxtIsInTheCameraFrame) {
  TumFixture fx;
  fx.dir = testing::ScratchDir() / "seq";
  fx.Write();
  testing::WriteText(fx.dir / "imu.txt", PlainImuTxt(41));
  auto src = OpenDataset(fx.dir);
  ASSERT_TRUE(src.ok()) << src.status().message();
  const auto& s = **src;
  EXPECT_EQ(s.layout(), "tum");
  ASSERT_EQ(s.imu().size(), 41u);
  EXPECT_TRUE(s.imu_has_gyro());
  EXPECT_EQ(s.imu()[3].t_ns, Ns("99.965000"));
  EXPECT_EQ(s.imu()[3].gyro_rad_s, Eigen::Vector3d(0.01, -0.02, 0.003));
  EXPECT_EQ(s.imu()[3].accel_m_s2, Eigen::Vector3d(0.1, -9.81, 0.25));
  ASSERT_TRUE(s.imu_from_cam().has_value());
  EXPECT_EQ(s.imu_from_cam()->translation, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.imu_from_cam()->rotation.coeffs(), Eigen::Quaterniond::Identity().coeffs());
  EXPECT_TRUE(HasDiagnostic(s, "imu_in_camera_frame", Severity::kInfo));
  EXPECT_FALSE(s.imu_noise().has_value());
  EXPECT_EQ(s.imu_time_offset_s(), 0.0);
}

TEST(TumLayout, PlainImuTxtWithCalibrationYamlExtrinsicNoiseAndTimeOffset) {
  TumFixture fx;
  fx.dir = testing::ScratchDir() / "seq";
  fx.Write();
  testing::WriteText(fx.dir / "imu.txt", PlainImuTxt(41));
  testing::WriteText(fx.dir / "calibration.yaml",
                     "camera:\n  model: pinhole\n  width: 32\n  height: 24\n  fx: 20\n  fy: 21\n  cx: 15.5\n"
                     "  cy: 11.5\ndepth_units_per_metre: 5000\nimu_from_cam:\n"
                     "  rotation_xyzw: [0, 0, 0, 1]\n  translation: [0.1, 0, 0]\n"
                     "imu_noise:\n  gyro_noise_density: 1e-4\n  gyro_random_walk: 2e-5\n"
                     "  accel_noise_density: 3e-3\n  accel_random_walk: 4e-4\nimu_time_offset_s: -0.0025\n");
  auto src = OpenDataset(fx.dir);
  ASSERT_TRUE(src.ok()) << src.status().message();
  const auto& s = **src;
  ASSERT_TRUE(s.imu_from_cam().has_value());
  EXPECT_EQ(s.imu_from_cam()->translation, Eigen::Vector3d(0.1, 0, 0));
  EXPECT_EQ(testing::FindDiagnostic(s, "imu_in_camera_frame"), nullptr);
  ASSERT_TRUE(s.imu_noise().has_value());
  EXPECT_DOUBLE_EQ(s.imu_noise()->gyro_noise_density, 1e-4);
  EXPECT_DOUBLE_EQ(s.imu_noise()->gyro_random_walk, 2e-5);
  EXPECT_DOUBLE_EQ(s.imu_noise()->accel_noise_density, 3e-3);
  EXPECT_DOUBLE_EQ(s.imu_noise()->accel_random_walk, 4e-4);
  EXPECT_DOUBLE_EQ(s.imu_time_offset_s(), -0.0025);
}

// Bad lines fail OpenDataset with a message naming imu.txt and the line.
TEST(TumLayout, PlainImuTxtBadLineNamesFileAndLine) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"99.96 0.01 -0.02 0.0 0.1 -9.81\n", "expected 7 values"},             // 6 values
      {"99.96 0.01 -0.02 0.0 0.1 -9.81 0.25 7\n", "expected 7 values"},      // 8 values
      {"99.96 0.01 -0.02 nan 0.1 -9.81 0.25\n", "finite number"},            // NaN
      {"99.96 0.01 -0.02 x 0.1 -9.81 0.25\n", "finite number"},              // not a number
      {"99.95 0.01 -0.02 0.0 0.1 -9.81 0.25\n", "duplicated stamp 99.95"},   // repeats line 2
      {"99.90 0.01 -0.02 0.0 0.1 -9.81 0.25\n", "unsorted stamp 99.90"},     // goes back
      {"abc 0.01 -0.02 0.0 0.1 -9.81 0.25\n", "expected a stamp in seconds"}};
  for (const auto& [line, what] : cases) {
    TumFixture fx;
    fx.dir = testing::ScratchDir() / "seq";
    fx.Write();
    testing::WriteText(fx.dir / "imu.txt",
                       "# timestamp gx gy gz ax ay az\n99.95 0.01 -0.02 0.0 0.1 -9.81 0.25\n" + line +
                           "100.0 0.01 -0.02 0.0 0.1 -9.81 0.25\n");
    auto src = OpenDataset(fx.dir);
    ASSERT_FALSE(src.ok()) << line;
    EXPECT_EQ(src.status().code(), StatusCode::kParseError) << line;
    const std::string& msg = src.status().message();
    EXPECT_NE(msg.find((fx.dir / "imu.txt").string() + ":3"), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
}

TEST(TumLayout, Eth3dCalibrationTxt) {
  TumFixture fx;
  fx.dir = testing::ScratchDir() / "seq";
  fx.Write();
  testing::WriteText(fx.dir / "calibration.txt", "30.5 31.5 16 12\n");
  auto src = OpenDataset(fx.dir);
  ASSERT_TRUE(src.ok()) << src.status().message();
  EXPECT_EQ((*src)->layout(), "eth3d");
  EXPECT_DOUBLE_EQ((*src)->camera().fx, 30.5);
  EXPECT_DOUBLE_EQ((*src)->camera().fy, 31.5);
  EXPECT_EQ((*src)->camera().width, fx.w);
}

TEST(SynthLayout, CalibrationYamlImuCsvAndMarker) {
  TumFixture fx;
  fx.dir = testing::ScratchDir() / "synth";
  fx.Write();
  testing::WriteText(fx.dir / "semslam_synth.json", R"({"seed": 1, "gravity_world": [0, 0, -9.81]})");
  testing::WriteText(fx.dir / "calibration.yaml",
                     "camera:\n  model: pinhole\n  width: 32\n  height: 24\n  fx: 20\n  fy: 21\n  cx: 15.5\n"
                     "  cy: 11.5\n  distortion: [0, 0, 0, 0]\ndepth_units_per_metre: 5000\nimu_from_cam:\n"
                     "  rotation_xyzw: [0, 0, 0, 1]\n  translation: [0.1, 0, 0]\n");
  std::string imu =
      "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],"
      "a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n";
  for (int k = 0; k <= 40; ++k)
    imu += std::to_string(100000000000LL + k * 5000000LL) + ",0.01,0.02," + std::to_string(k) + ",0,0,9.81\n";
  testing::WriteText(fx.dir / "imu.csv", imu);
  auto src = OpenDataset(fx.dir);
  ASSERT_TRUE(src.ok()) << src.status().message();
  const auto& s = **src;
  EXPECT_EQ(s.layout(), "synth");
  EXPECT_DOUBLE_EQ(s.camera().fx, 20.0);
  EXPECT_DOUBLE_EQ(s.camera().fy, 21.0);
  EXPECT_DOUBLE_EQ(s.camera().cx, 15.5);
  EXPECT_EQ(testing::FindDiagnostic(s, "camera_defaulted"), nullptr);
  ASSERT_EQ(s.imu().size(), 41u);
  EXPECT_TRUE(s.imu_has_gyro());
  ASSERT_TRUE(s.imu_from_cam().has_value());
  EXPECT_NEAR(s.imu_from_cam()->translation.x(), 0.1, 1e-12);
  ASSERT_TRUE(s.gravity_world().has_value());
  EXPECT_DOUBLE_EQ(s.gravity_world()->z(), -9.81);
  auto f0 = s.Read(0), f1 = s.Read(1);
  ASSERT_TRUE(f0.ok() && f1.ok());
  EXPECT_EQ(f0->imu.size(), 1u);  // the sample at exactly t0
  ASSERT_EQ(f1->imu.size(), 6u);  // 100.005 .. 100.030 s
  EXPECT_DOUBLE_EQ(f1->imu.front().gyro_rad_s.z(), 1.0);
  EXPECT_DOUBLE_EQ(f1->imu.back().gyro_rad_s.z(), 6.0);
}

// ---- diagnostics ----

TEST(Diagnostics, NanosecondStampsInATumList) {
  TumFixture fx;
  fx.dir = testing::ScratchDir() / "seq";
  fx.Write();
  std::string rgb;
  for (int i = 0; i < fx.n; ++i) {
    const std::string t = testing::Sec(fx.rgb_t[i]);
    rgb += std::to_string(Ns(t)) + " rgb/" + t + ".png\n";
  }
  testing::WriteText(fx.dir / "rgb.txt", rgb);
  auto src = OpenDataset(fx.dir, testing::LenientOpenOptions());
  ASSERT_TRUE(src.ok()) << src.status().message();
  const auto* d = testing::FindDiagnostic(**src, "stamp_units");
  ASSERT_NE(d, nullptr) << testing::AllDiagnostics(**src);
  EXPECT_EQ(d->severity, Severity::kError);
  EXPECT_NE(d->message.find("rgb.txt"), std::string::npos);
  EXPECT_NE(d->message.find("nanoseconds"), std::string::npos);
  EXPECT_FALSE(OpenDataset(fx.dir).ok());
}

TEST(Diagnostics, StampsOutsideTheStampRangeNameTheFileAndLine) {
  // -2^63 ns written as nanoseconds (fuzz_dataset_tum's three overflows), and 9.2e9 s: both
  // inside int64 but outside core's stamp range, so they are errors at the line, not stamps.
  for (const std::string bad : {"-9223372036854775808", "9.2e9"}) {
    SCOPED_TRACE(bad);
    TumFixture fx;
    fx.dir = testing::ScratchDir() / "seq";
    fx.Write();
    std::string rgb = "# color images\n";
    for (int i = 0; i < fx.n; ++i) {
      const std::string t = testing::Sec(fx.rgb_t[i]);
      rgb += (i == 2 ? bad : t) + " rgb/" + t + ".png\n";
    }
    testing::WriteText(fx.dir / "rgb.txt", rgb);
    const auto src = OpenDataset(fx.dir, testing::LenientOpenOptions());
    ASSERT_FALSE(src.ok());
    const std::string m = src.status().message();
    EXPECT_NE(m.find("rgb.txt:4"), std::string::npos) << m;
    EXPECT_NE(m.find("'" + bad + "' is out of range"), std::string::npos) << m;
  }
}

TEST(Diagnostics, AssociationTolerancesAreBounded) {
  TumFixture fx;
  fx.dir = testing::ScratchDir() / "seq";
  fx.Write();
  for (const auto& [field, value] : std::vector<std::pair<std::string, double>>{
           {"max_time_diff_s", 1e300}, {"time_offset_s", -2e6}, {"max_gt_gap_s", 1e7}}) {
    SCOPED_TRACE(field);
    OpenOptions o;
    if (field == "max_time_diff_s") o.max_time_diff_s = value;
    if (field == "time_offset_s") o.time_offset_s = value;
    if (field == "max_gt_gap_s") o.max_gt_gap_s = value;
    const auto src = OpenDataset(fx.dir, o);
    ASSERT_FALSE(src.ok());
    EXPECT_NE(src.status().message().find(field), std::string::npos) << src.status().message();
  }
  OpenOptions widest;
  widest.max_time_diff_s = OpenOptions::kMaxTimeToleranceS;
  widest.time_offset_s = -OpenOptions::kMaxTimeToleranceS;
  EXPECT_TRUE(widest.Check().ok());
}

TEST(Diagnostics, SecondsInAnEurocCsv) {
  const fs::path dir = testing::ScratchDir() / "euroc";
  const fs::path cam = dir / "mav0" / "cam0";
  testing::WriteText(cam / "data.csv",
                     "#timestamp [ns],filename\n1403715273.262142976,a.png\n1403715273.312143104,b.png\n");
  cv::Mat g(48, 64, CV_8UC1, cv::Scalar(7));
  fs::create_directories(cam / "data");
  ASSERT_TRUE(cv::imwrite((cam / "data" / "a.png").string(), g));
  ASSERT_TRUE(cv::imwrite((cam / "data" / "b.png").string(), g));
  testing::WriteText(cam / "sensor.yaml",
                     "%YAML:1.0\nsensor_type: camera\nT_BS:\n  cols: 4\n  rows: 4\n  data: [1.0, 0.0, 0.0, 0.0,\n"
                     "         0.0, 1.0, 0.0, 0.0,\n         0.0, 0.0, 1.0, 0.0,\n         0.0, 0.0, 0.0, 1.0]\n"
                     "rate_hz: 20\nresolution: [64, 48]\ncamera_model: pinhole\nintrinsics: [50.0, 50.0, 32.0, 24.0]\n"
                     "distortion_model: radial-tangential\ndistortion_coefficients: [0.0, 0.0, 0.0, 0.0]\n");
  auto src = OpenDataset(dir, testing::LenientOpenOptions());
  ASSERT_TRUE(src.ok()) << src.status().message();
  EXPECT_EQ((*src)->layout(), "euroc");
  const auto* d = testing::FindDiagnostic(**src, "stamp_units");
  ASSERT_NE(d, nullptr) << testing::AllDiagnostics(**src);
  EXPECT_EQ(d->severity, Severity::kError);
  EXPECT_NE(d->message.find("data.csv"), std::string::npos);
}

TEST(Diagnostics, ImplausibleMedianDepth) {
  TumFixture fx;
  fx.dir = testing::ScratchDir() / "seq";
  fx.depth_base = 250;  // 0.05 m at 5000/m: the files are not at the TUM scale
  fx.Write();
  auto src = OpenDataset(fx.dir);
  ASSERT_TRUE(src.ok()) << src.status().message();  // a warning, not an error
  const auto* d = testing::FindDiagnostic(**src, "depth_scale_implausible");
  ASSERT_NE(d, nullptr) << testing::AllDiagnostics(**src);
  EXPECT_EQ(d->severity, Severity::kWarning);
  EXPECT_NE(d->message.find(".png"), std::string::npos) << d->message;
  EXPECT_NE(d->message.find("median depth"), std::string::npos) << d->message;

  TumFixture far;
  far.dir = testing::ScratchDir() / "far";
  far.depth_base = 60000 - 200;  // ~12 m: fine
  far.Write();
  auto ok = OpenDataset(far.dir);
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(testing::FindDiagnostic(**ok, "depth_scale_implausible"), nullptr);
}

TEST(Diagnostics, MissingFileIsNamed) {
  TumFixture fx;
  fx.dir = testing::ScratchDir() / "seq";
  fx.Write();
  const fs::path gone = fx.dir / "rgb" / (testing::Sec(fx.rgb_t[3]) + ".png");
  fs::remove(gone);
  auto strict = OpenDataset(fx.dir);
  ASSERT_FALSE(strict.ok());
  EXPECT_NE(strict.status().message().find(gone.string()), std::string::npos) << strict.status().message();
  auto src = OpenDataset(fx.dir, testing::LenientOpenOptions());
  ASSERT_TRUE(src.ok());
  const auto* d = testing::FindDiagnostic(**src, "missing_file");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->severity, Severity::kError);
  EXPECT_NE(d->message.find(gone.string()), std::string::npos);
  // Reading that frame names the file too; the others still read.
  auto f = (*src)->Read(3);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.status().message().find(gone.filename().string()), std::string::npos) << f.status().message();
  EXPECT_TRUE((*src)->Read(0).ok());
}

TEST(Diagnostics, UnreadableFileIsNamed) {
  TumFixture fx;
  fx.dir = testing::ScratchDir() / "seq";
  fx.Write();
  const fs::path broken = fx.dir / "depth" / (testing::Sec(fx.depth_t[2]) + ".png");  // the sampled middle frame
  testing::WriteText(broken, "this is not a PNG");
  auto src = OpenDataset(fx.dir, testing::LenientOpenOptions());
  ASSERT_TRUE(src.ok());
  const auto* d = testing::FindDiagnostic(**src, "unreadable_file");
  ASSERT_NE(d, nullptr) << testing::AllDiagnostics(**src);
  EXPECT_EQ(d->severity, Severity::kError);
  EXPECT_NE(d->message.find(broken.filename().string()), std::string::npos) << d->message;
}

TEST(Diagnostics, NonFiniteGroundTruth) {
  TumFixture fx;
  fx.dir = testing::ScratchDir() / "seq";
  fx.Write();
  std::string gt = testing::ReadText(fx.dir / "groundtruth.txt");
  gt += "101.5 nan 0 0 0 0 0 1\n";  // line 114: 2 header lines + 111 poses + this
  testing::WriteText(fx.dir / "groundtruth.txt", gt);
  auto src = OpenDataset(fx.dir, testing::LenientOpenOptions());
  ASSERT_TRUE(src.ok());
  const auto* d = testing::FindDiagnostic(**src, "gt_non_finite");
  ASSERT_NE(d, nullptr) << testing::AllDiagnostics(**src);
  EXPECT_EQ(d->severity, Severity::kError);
  EXPECT_NE(d->message.find("groundtruth.txt:114"), std::string::npos) << d->message;
  EXPECT_FALSE(OpenDataset(fx.dir).ok());
}

TEST(Diagnostics, PartialGroundTruthCoverage) {
  TumFixture fx;
  fx.dir = testing::ScratchDir() / "seq";
  fx.gt_t1 = 100.04;  // frames at 100.000 and 100.033 covered; 100.067 and 100.100 not
  fx.Write();
  auto src = OpenDataset(fx.dir);
  ASSERT_TRUE(src.ok()) << src.status().message();
  const auto* d = testing::FindDiagnostic(**src, "gt_partial_coverage");
  ASSERT_NE(d, nullptr) << testing::AllDiagnostics(**src);
  EXPECT_EQ(d->severity, Severity::kWarning);
  EXPECT_NE(d->message.find("50.0%"), std::string::npos) << d->message;
  EXPECT_NE(d->message.find("2 of 4"), std::string::npos) << d->message;
  EXPECT_TRUE((*src)->Read(1)->gt_world_from_cam.has_value());
  EXPECT_FALSE((*src)->Read(2)->gt_world_from_cam.has_value());
}

TEST(Diagnostics, ImuStampsInSecondsBesideNanosecondFrames) {
  TumFixture fx;
  fx.dir = testing::ScratchDir() / "seq";
  fx.Write();
  std::string imu = "#timestamp [ns],w_RS_S_x,w_RS_S_y,w_RS_S_z,a_RS_S_x,a_RS_S_y,a_RS_S_z\n";
  for (int k = 0; k < 10; ++k) imu += std::to_string(100 + k) + ",0,0,0,0,0,9.81\n";  // seconds, not ns
  testing::WriteText(fx.dir / "imu.csv", imu);
  auto src = OpenDataset(fx.dir);
  ASSERT_TRUE(src.ok()) << src.status().message();
  const auto* d = testing::FindDiagnostic(**src, "imu_no_overlap");
  ASSERT_NE(d, nullptr) << testing::AllDiagnostics(**src);
  EXPECT_EQ(d->severity, Severity::kWarning);
  EXPECT_NE(d->message.find("seconds/ns"), std::string::npos) << d->message;
  for (size_t i = 1; i < (*src)->size(); ++i) EXPECT_TRUE((*src)->Read(i)->imu.empty());
}

TEST(Diagnostics, NoLayoutListsWhatWasLookedFor) {
  const fs::path dir = testing::ScratchDir();
  auto layout = datasets::DetectLayout(dir);
  ASSERT_FALSE(layout.ok());
  EXPECT_NE(layout.status().message().find("rgb.txt"), std::string::npos);
  EXPECT_NE(layout.status().message().find("mav0"), std::string::npos);
  OpenOptions bad;
  bad.layout = "kitti";
  EXPECT_FALSE(bad.Check().ok());
  EXPECT_FALSE(OpenDataset(dir, bad).ok());
  EXPECT_FALSE(OpenDataset(dir / "absent").ok());
}

// ---- dataset properties the stages need (FrameSource accessors) ----

TEST(DatasetProperties, TumWithoutImuNoiseFlagOrGravity) {
  TumFixture fx;
  fx.dir = testing::ScratchDir() / "seq";
  fx.Write();
  auto src = OpenDataset(fx.dir);
  ASSERT_TRUE(src.ok()) << src.status().message();
  EXPECT_FALSE((*src)->has_imu());
  EXPECT_FALSE((*src)->imu_from_cam().has_value());
  EXPECT_FALSE((*src)->depth_noise_free());  // a real sensor's layout
  EXPECT_FALSE((*src)->gravity_world().has_value());
}

TEST(DatasetProperties, SynthDepthNoiseFreeFromItsMetadata) {
  TumFixture fx;
  fx.dir = testing::ScratchDir() / "synth";
  fx.Write();
  const auto open_with = [&](const std::string& json) {
    testing::WriteText(fx.dir / "semslam_synth.json", json);
    auto src = OpenDataset(fx.dir);
    EXPECT_TRUE(src.ok()) << src.status().message();
    EXPECT_EQ((*src)->layout(), "synth");
    return src.ok() && (*src)->depth_noise_free();
  };
  EXPECT_TRUE(open_with(R"({"options": {"depth_noise": {"enabled": false}}})"));
  EXPECT_FALSE(open_with(R"({"options": {"depth_noise": {"enabled": true}}})"));
  EXPECT_FALSE(open_with(R"({"options": {"depth_noise": {"enabled": "no"}}})"));  // not a boolean
  EXPECT_FALSE(open_with(R"({"seed": 1})"));                                     // not declared
  EXPECT_FALSE(open_with("{ not json"));
  // The same declaration in a TUM folder's stray file means nothing.
  fs::rename(fx.dir / "semslam_synth.json", fx.dir / "other.json");
  auto tum = OpenDataset(fx.dir);
  ASSERT_TRUE(tum.ok());
  EXPECT_FALSE((*tum)->depth_noise_free());
}

TEST(DatasetProperties, SynthImuPresenceAndExtrinsic) {
  TumFixture fx;
  fx.dir = testing::ScratchDir() / "synth";
  fx.Write();
  testing::WriteText(fx.dir / "semslam_synth.json", R"({"gravity_world": [0, 0, -9.81]})");
  testing::WriteText(fx.dir / "calibration.yaml",
                     "camera:\n  model: pinhole\n  width: 32\n  height: 24\n  fx: 20\n  fy: 21\n  cx: 15.5\n"
                     "  cy: 11.5\n  distortion: [0, 0, 0, 0]\ndepth_units_per_metre: 5000\nimu_from_cam:\n"
                     "  rotation_xyzw: [0, 0, 0, 1]\n  translation: [0, 0.2, 0]\n");
  std::string imu = "#timestamp [ns],wx,wy,wz,ax,ay,az\n";
  for (int k = 0; k <= 20; ++k) imu += std::to_string(100000000000LL + k * 5000000LL) + ",0,0,0,0,0,9.81\n";
  testing::WriteText(fx.dir / "imu.csv", imu);
  auto src = OpenDataset(fx.dir);
  ASSERT_TRUE(src.ok()) << src.status().message();
  EXPECT_TRUE((*src)->has_imu());
  ASSERT_TRUE((*src)->imu_from_cam().has_value());
  EXPECT_NEAR((*src)->imu_from_cam()->translation.y(), 0.2, 1e-12);
  ASSERT_TRUE((*src)->gravity_world().has_value());
  EXPECT_DOUBLE_EQ((*src)->gravity_world()->z(), -9.81);
}

TEST(DatasetProperties, GravityDirectionFileInTheFolderOrItsParent) {
  TumFixture fx;
  const fs::path scene = testing::ScratchDir() / "scene";
  fx.dir = scene / "seq-01";
  fx.Write();
  // In the parent (a 7-Scenes scene folder above its sequences).
  testing::WriteText(scene / "gravity-direction.txt", "0.1 -0.9 0.2\n");
  auto src = OpenDataset(fx.dir);
  ASSERT_TRUE(src.ok()) << src.status().message();
  ASSERT_TRUE((*src)->gravity_world().has_value());
  EXPECT_DOUBLE_EQ((*src)->gravity_world()->x(), 0.1);
  EXPECT_DOUBLE_EQ((*src)->gravity_world()->y(), -0.9);
  EXPECT_DOUBLE_EQ((*src)->gravity_world()->z(), 0.2);
  // The folder's own file wins.
  testing::WriteText(fx.dir / "gravity-direction.txt", "0 0 -1\n");
  src = OpenDataset(fx.dir);
  ASSERT_TRUE(src.ok());
  ASSERT_TRUE((*src)->gravity_world().has_value());
  EXPECT_DOUBLE_EQ((*src)->gravity_world()->z(), -1.0);
  // A file without a usable vector is named in a warning and ignored (the parent's is used).
  testing::WriteText(fx.dir / "gravity-direction.txt", "0 0 0\n");
  src = OpenDataset(fx.dir);
  ASSERT_TRUE(src.ok());
  const auto* d = testing::FindDiagnostic(**src, "unreadable_file");
  ASSERT_NE(d, nullptr) << testing::AllDiagnostics(**src);
  EXPECT_NE(d->message.find((fx.dir / "gravity-direction.txt").string()), std::string::npos) << d->message;
  ASSERT_TRUE((*src)->gravity_world().has_value());
  EXPECT_DOUBLE_EQ((*src)->gravity_world()->x(), 0.1);
}

}  // namespace
}  // namespace semslam
