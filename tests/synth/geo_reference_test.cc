// dataset synth --scene terrain --geo against GeographicLib's own geodetic <-> ECEF conversion:
// every frame's ECEF camera centre (groundtruth_ecef.txt) must be Geocentric::Forward of its
// geodetic.csv row, and the ENU ground truth must be LocalCartesian::Forward of the same row,
// to 1 mm. Distances alone cannot see a wrong rotation of the ENU frame (issue 15, item 1).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/LocalCartesian.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "semslam/io/trajectory_io.h"
#include "semslam/synth/synth.h"
#include "test_paths.h"

namespace semslam::synth {
namespace {
namespace fs = std::filesystem;

struct GeodeticRow {
  double lat_deg = 0, lon_deg = 0, alt_m = 0;
};

std::vector<GeodeticRow> ReadGeodeticCsv(const fs::path& path) {
  std::vector<GeodeticRow> rows;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream s(line);
    std::string stamp;
    GeodeticRow r;
    s >> stamp >> r.lat_deg >> r.lon_deg >> r.alt_m;
    EXPECT_FALSE(s.fail()) << line;
    rows.push_back(r);
  }
  return rows;
}

Eigen::Matrix3d EcefRotationOfEnuAt(double lat_deg, double lon_deg, double alt_m) {
  double X, Y, Z;
  std::vector<double> M(9);
  GeographicLib::Geocentric::WGS84().Forward(lat_deg, lon_deg, alt_m, X, Y, Z, M);
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = M[r * 3 + c];
  return R;
}

void CheckGeoReference(double lat0, double lon0, double alt0, const std::string& name) {
  SCOPED_TRACE(name);
  const fs::path dir = testing::ScratchDir() / name;
  SynthOptions o;
  o.out_dir = dir;
  o.frames = 6;
  o.width = 80;
  o.height = 60;
  o.seed = 3;
  o.scene = SceneKind::kTerrain;
  o.trajectory = "survey_oblique";
  o.geo_reference = true;
  o.origin_lat_deg = lat0;
  o.origin_lon_deg = lon0;
  o.origin_alt_m = alt0;
  auto sum = RunSynth(o);
  ASSERT_TRUE(sum.ok()) << sum.status().ToString();

  auto enu = io::ReadTrajectory(dir / "groundtruth.txt");
  auto ecef = io::ReadTrajectory(dir / "groundtruth_ecef.txt");
  ASSERT_TRUE(enu.ok() && ecef.ok());
  const std::vector<GeodeticRow> rows = ReadGeodeticCsv(dir / "geodetic.csv");
  ASSERT_EQ(rows.size(), enu->size());
  ASSERT_EQ(ecef->size(), enu->size());

  const GeographicLib::LocalCartesian local(lat0, lon0, alt0, GeographicLib::Geocentric::WGS84());
  const Eigen::Matrix3d ecef_R_enu = EcefRotationOfEnuAt(lat0, lon0, alt0);
  double max_ecef_m = 0, max_enu_m = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    Eigen::Vector3d from_geodetic, enu_from_geodetic;
    GeographicLib::Geocentric::WGS84().Forward(rows[i].lat_deg, rows[i].lon_deg, rows[i].alt_m, from_geodetic.x(),
                                               from_geodetic.y(), from_geodetic.z());
    local.Forward(rows[i].lat_deg, rows[i].lon_deg, rows[i].alt_m, enu_from_geodetic.x(), enu_from_geodetic.y(),
                  enu_from_geodetic.z());
    max_ecef_m = std::max(max_ecef_m, (ecef->pose(i).translation - from_geodetic).norm());
    max_enu_m = std::max(max_enu_m, (enu->pose(i).translation - enu_from_geodetic).norm());
    // The camera's orientation in ECEF is the ENU frame's rotation at the origin times its ENU rotation.
    const Eigen::Matrix3d expected = ecef_R_enu * enu->pose(i).rotation.toRotationMatrix();
    EXPECT_LT((ecef->pose(i).rotation.toRotationMatrix() - expected).norm(), 1e-9) << "frame " << i;
  }
  EXPECT_LT(max_ecef_m, 1e-3);
  EXPECT_LT(max_enu_m, 1e-3);

  // geo.json's ecef_from_enu: the origin's ECEF position and the ENU axes there (z = the
  // ellipsoid normal, x = east).
  std::ifstream in(dir / "geo.json");
  const nlohmann::json g = nlohmann::json::parse(in);
  const auto& q = g.at("ecef_from_enu").at("rotation_xyzw");
  const Eigen::Quaterniond rotation(q[3].get<double>(), q[0].get<double>(), q[1].get<double>(), q[2].get<double>());
  EXPECT_LT((rotation.toRotationMatrix() - ecef_R_enu).norm(), 1e-9);
  const double lat = lat0 * M_PI / 180, lon = lon0 * M_PI / 180;
  const Eigen::Vector3d normal(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
  const Eigen::Vector3d east(-std::sin(lon), std::cos(lon), 0);
  EXPECT_LT((rotation * Eigen::Vector3d::UnitZ() - normal).norm(), 1e-12);
  EXPECT_LT((rotation * Eigen::Vector3d::UnitX() - east).norm(), 1e-12);
}

TEST(SynthGeoReference, EcefAndGeodeticAgreeWithGeographicLibPerFrame) {
  CheckGeoReference(47.3769, 8.5417, 408.0, "zurich");        // the default origin
  CheckGeoReference(-33.8568, 151.2153, 20.0, "sydney");     // southern and eastern hemispheres
  CheckGeoReference(64.1466, -21.9426, 0.0, "reykjavik");    // high latitude, west of Greenwich
}

}  // namespace
}  // namespace semslam::synth
