// mvs::georef: the fix file reader, ENU <-> WGS84 through GeographicLib, and the Sim(3) from camera
// centres to ENU fixes against exact truth.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "semslam/mvs/georef.h"
#include "test_paths.h"

namespace semslam::mvs {
namespace {
namespace fs = std::filesystem;

const GeoPoint kGeoTestOrigin{47.3769, 8.5417, 408.0};

// Camera centres of two survey lines joined by a turn (60 m up, 120 m long, 20 m apart).
std::vector<Eigen::Vector3d> GeoTestCentres() {
  std::vector<Eigen::Vector3d> c;
  for (int i = 0; i <= 10; ++i) c.emplace_back(-60.0 + 12.0 * i, 0.0, 60.0);
  for (int i = 0; i <= 10; ++i) c.emplace_back(60.0 - 12.0 * i, 20.0, 61.0);
  return c;
}

TEST(GeoRef, EnuToGeodeticAndBackIsExact) {
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1000, -2000, 50),
                                   Eigen::Vector3d(-35000, 12000, -300), Eigen::Vector3d(0.25, 0.5, 1200)}) {
    const GeoPoint p = EnuToGeodetic(kGeoTestOrigin, x);
    EXPECT_LT((GeodeticToEnu(kGeoTestOrigin, p) - x).norm(), 1e-6) << x.transpose();
    // ECEF of the point two ways: through the ENU frame at the origin, and as the origin of its own.
    EXPECT_LT((EcefFromEnu(kGeoTestOrigin) * x - EcefFromEnu(p).translation).norm(), 1e-6) << x.transpose();
  }
  // Axes: 10 m up is +z; north is +y; east is +x.
  EXPECT_LT((GeodeticToEnu(kGeoTestOrigin, {47.3769, 8.5417, 418.0}) - Eigen::Vector3d(0, 0, 10)).norm(), 1e-9);
  const Eigen::Vector3d north = GeodeticToEnu(kGeoTestOrigin, {47.3779, 8.5417, 408.0});
  EXPECT_NEAR(north.y(), 111.2, 0.5);  // 0.001 deg of latitude at 47 deg
  EXPECT_NEAR(north.x(), 0.0, 1e-9);
  const GeoPoint back = EnuToGeodetic(kGeoTestOrigin, GeodeticToEnu(kGeoTestOrigin, {47.5, 8.3, 1000.0}));
  EXPECT_NEAR(back.lat_deg, 47.5, 1e-10);
  EXPECT_NEAR(back.lon_deg, 8.3, 1e-10);
  EXPECT_NEAR(back.alt_m, 1000.0, 1e-6);
}

TEST(GeoRef, Sim3RecoversScaleRotationTranslationFromNoisyFixesWithOutliers) {
  const std::vector<Eigen::Vector3d> world_metric = GeoTestCentres();
  // The input's frame: an arbitrary similarity away from ENU (a monocular model's scale and frame).
  const Sim3d truth(2.5, Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -0.5, 0.8).normalized())),
                    Eigen::Vector3d(150, -80, 20));
  std::vector<Eigen::Vector3d> world, enu;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.05);
  for (const Eigen::Vector3d& c : world_metric) {
    world.push_back(truth.Inverse() * c);
    // One statement per draw: the order of a constructor's arguments is unspecified (GCC and
    // clang draw x and z the other way round, so the two builds saw different fixes).
    const double nx = noise(rng), ny = noise(rng), nz = noise(rng);
    enu.push_back(c + Eigen::Vector3d(nx, ny, nz));
  }
  enu[4] += Eigen::Vector3d(40, 0, 0);  // two wrong fixes
  enu[15] += Eigen::Vector3d(0, -25, 10);
  auto a = AlignToEnu(world, enu, GeoAlignOptions{}, "fixes.csv");
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(a->fixes, 22u);
  EXPECT_EQ(a->inliers, 20u);
  EXPECT_FALSE(a->inlier[4]);
  EXPECT_FALSE(a->inlier[15]);
  // Bounds from the noise: over 2000 noise seeds of this set-up the relative scale error reaches
  // 0.96e-3, the rotation error 3.97e-3 rad (median 0.88e-3: about 0.05 m over the +-10 m that
  // the two lines give the roll about their direction) and the largest error of an aligned
  // camera centre 0.097 m (median 0.044). The translation itself is not compared: it is the
  // error at the input frame's origin, 170 m from the fixes, where the rotation error alone moves
  // it 0.1-0.4 m.
  EXPECT_NEAR(a->enu_from_world.scale, truth.scale, 1.5e-3 * truth.scale);
  EXPECT_LT(a->enu_from_world.rotation.angularDistance(truth.rotation), 5e-3);
  double worst_centre = 0;
  for (size_t i = 0; i < world.size(); ++i)
    worst_centre = std::max(worst_centre, (a->enu_from_world * world[i] - world_metric[i]).norm());
  EXPECT_LT(worst_centre, 0.15);
  // The residual is the fixes' noise: 0.05 m per axis, ~0.087 m in 3D.
  EXPECT_GT(a->rms_m, 0.05);
  EXPECT_LT(a->rms_m, 0.12);
  // Exact fixes: exact Sim(3).
  auto exact = AlignToEnu(world, world_metric, GeoAlignOptions{}, "fixes.csv");
  ASSERT_TRUE(exact.ok());
  EXPECT_NEAR(exact->enu_from_world.scale, truth.scale, 1e-9);
  EXPECT_LT(exact->enu_from_world.rotation.angularDistance(truth.rotation), 1e-9);
  EXPECT_LT((exact->enu_from_world.translation - truth.translation).norm(), 1e-7);
  EXPECT_LT(exact->rms_m, 1e-7);
}

TEST(GeoRef, Sim3RefusesTooFewCollinearOrInconsistentFixes) {
  const std::vector<Eigen::Vector3d> c = GeoTestCentres();
  auto two = AlignToEnu({c[0], c[5]}, {c[0], c[5]}, GeoAlignOptions{}, "f.csv");
  ASSERT_FALSE(two.ok());
  EXPECT_NE(two.status().message().find("at least 3"), std::string::npos) << two.status().ToString();
  const std::vector<Eigen::Vector3d> line(c.begin(), c.begin() + 11);  // one straight survey line
  auto collinear = AlignToEnu(line, line, GeoAlignOptions{}, "f.csv");
  ASSERT_FALSE(collinear.ok());
  EXPECT_NE(collinear.status().message().find("collinear"), std::string::npos) << collinear.status().ToString();
  // Fixes of another flight: no Sim(3) fits most of them.
  std::vector<Eigen::Vector3d> random;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-100, 100);
  for (size_t i = 0; i < c.size(); ++i) random.emplace_back(u(rng), u(rng), u(rng));
  auto wrong = AlignToEnu(c, random, GeoAlignOptions{}, "f.csv");
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.status().message().find("f.csv"), std::string::npos);
  // Noise far above the limit: all inliers at a 100 m threshold, but a 20 m RMS is refused.
  std::normal_distribution<double> big(0.0, 12.0);
  std::vector<Eigen::Vector3d> noisy;
  for (const Eigen::Vector3d& p : c) noisy.push_back(p + Eigen::Vector3d(big(rng), big(rng), big(rng)));
  GeoAlignOptions loose;
  loose.inlier_threshold_m = 100;
  auto absurd = AlignToEnu(c, noisy, loose, "f.csv");
  ASSERT_FALSE(absurd.ok());
  EXPECT_NE(absurd.status().message().find("RMS residual"), std::string::npos) << absurd.status().ToString();
}

fs::path GeoWriteFile(const fs::path& dir, const std::string& name, const std::string& text) {
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return dir / name;
}

TEST(GeoRef, ReadsTheGeneratorsGeodeticCsvAndNamesFileAndLineOfBadInput) {
  const fs::path dir = testing::ScratchDir();
  auto ok = ReadGeoFixes(GeoWriteFile(dir, "geodetic.csv",
                                      "# timestamp [s],lat [deg],lon [deg],alt [m] (WGS84 ellipsoidal height)\n"
                                      "1.000000,47.3769000000,8.5417000000,468.0000\n"
                                      "2.000000, 47.3769539, 8.5417 ,468.5\n"));
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  ASSERT_EQ(ok->size(), 2u);
  EXPECT_EQ((*ok)[1].name, "2.000000");
  EXPECT_DOUBLE_EQ((*ok)[1].position.lat_deg, 47.3769539);
  EXPECT_EQ((*ok)[1].line, 3u);
  auto header = ReadGeoFixes(GeoWriteFile(dir, "h.csv", "name,lat,lon,alt\r\nimg_01.jpg,1,2,3\r\n"));
  ASSERT_TRUE(header.ok()) << header.status().ToString();
  EXPECT_EQ((*header)[0].name, "img_01.jpg");
  const std::pair<const char*, const char*> bad[] = {
      {"a,47,8\n", "3 column(s)"},
      {"a,47,8,400\nb,nan,8,400\n", "lat 'nan'"},
      {"a,91,8,400\n", "outside [-90, 90]"},
      {"a,47,181,400\n", "outside [-180, 180]"},
      {"a,47,8,x\n", "alt 'x'"},
      {"a,47,8,400\na,47,8,401\n", "appears twice"},
      {"# only a comment\n", "no fix"},
  };
  for (const auto& [text, what] : bad) {
    auto r = ReadGeoFixes(GeoWriteFile(dir, "bad.csv", text));
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_NE(r.status().message().find(what), std::string::npos) << r.status().ToString();
    EXPECT_NE(r.status().message().find("bad.csv"), std::string::npos) << r.status().ToString();
  }
  auto nan_line = ReadGeoFixes(GeoWriteFile(dir, "bad.csv", "a,47,8,400\nb,nan,8,400\n"));
  EXPECT_NE(nan_line.status().message().find("bad.csv:2:"), std::string::npos) << nan_line.status().ToString();
  EXPECT_FALSE(ReadGeoFixes(dir / "absent.csv").ok());
  auto origin = ParseGeoPoint("47.5, 8.25,400", "--geo_origin");
  ASSERT_TRUE(origin.ok());
  EXPECT_DOUBLE_EQ(origin->lon_deg, 8.25);
  EXPECT_FALSE(ParseGeoPoint("47.5,8.25", "--geo_origin").ok());
  EXPECT_FALSE(ParseGeoPoint("-95,8.25,0", "--geo_origin").ok());
}

}  // namespace
}  // namespace semslam::mvs
