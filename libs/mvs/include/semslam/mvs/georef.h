// Scale and geo-reference for mvs_depth (issue 17 item 7): per-image GPS fixes (a CSV of name, lat,
// lon, alt; the generator's geodetic.csv is one), converted to a local East-North-Up frame at a
// WGS84 origin (GeographicLib::LocalCartesian), and the similarity enu_from_world that maps the
// camera centres of the input poses onto those ENU positions (Umeyama with scale inside a RANSAC
// over 3-point samples, then refit on the inliers; the RMS residual decides whether to trust it).
// GeographicLib stays inside georef.cc. docs/tools/mvs_depth.md ("Geo-reference"), docs/formats.md.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "semslam/core/rigid3.h"
#include "semslam/core/status.h"

namespace semslam::mvs {

// A WGS84 position: latitude and longitude in degrees, ellipsoidal height in metres.
struct GeoPoint {
  double lat_deg = 0;
  double lon_deg = 0;
  double alt_m = 0;
};

// One line of a fix file: the image / frame it belongs to and where its camera centre was.
struct GeoFix {
  std::string name;
  GeoPoint position;
  size_t line = 0;  // 1-based line in the file (for errors naming file:line)
};

// Reads `path`: one fix per line, `name,lat,lon,alt` (comma-separated, exactly 4 fields; spaces
// around fields ignored). Lines starting with '#' and empty lines are skipped; the first other line
// may be a header (its second field not a number and containing "lat"). Errors name file:line: a
// missing / extra column, a value that is not a finite number, |lat| > 90, |lon| > 180, |alt| >
// 1e5 m, an empty or repeated name, no fix at all.
Expected<std::vector<GeoFix>> ReadGeoFixes(const std::filesystem::path& path);

// "lat,lon,alt" (the --geo_origin option) with the same range checks; `what` names the option.
Expected<GeoPoint> ParseGeoPoint(const std::string& text, const std::string& what);

// Local ENU (x east, y north, z up, metres) at `origin` and back (GeographicLib::LocalCartesian on
// the WGS84 ellipsoid).
Eigen::Vector3d GeodeticToEnu(const GeoPoint& origin, const GeoPoint& p);
GeoPoint EnuToGeodetic(const GeoPoint& origin, const Eigen::Vector3d& enu);

// The ENU frame at `origin` in Earth-centred, Earth-fixed coordinates (as the generator's geo.json
// `ecef_from_enu`): rotation from the ENU axes to ECEF, translation the origin's ECEF position.
Rigid3d EcefFromEnu(const GeoPoint& origin);

struct GeoAlignOptions {
  double inlier_threshold_m = 10.0;  // RANSAC: a fix whose residual is within this is an inlier
  int ransac_iterations = 200;       // 3-point samples (all of them when fewer combinations exist)
  double max_rms_m = 5.0;            // refuse when the inliers' RMS residual exceeds this ...
  double max_rms_ratio = 0.1;        // ... or this fraction of the ENU positions' RMS spread
  double min_inlier_ratio = 0.5;     // refuse when fewer fixes than this fraction are inliers
  double min_spread_ratio = 1e-3;    // non-collinear: 2nd / 1st singular value of the centred centres
  uint64_t seed = 1;
  Status Check() const;
};

struct GeoAlignment {
  Sim3d enu_from_world;       // x_enu = scale * R * x_world + t
  double rms_m = 0;           // inliers' RMS residual |enu_from_world * c - enu| (metres)
  double max_residual_m = 0;  // largest inlier residual
  size_t fixes = 0;           // pairs given
  size_t inliers = 0;
  std::vector<bool> inlier;  // per pair
};

// enu_from_world with enu[i] ~ s R world[i] + t. Errors (InvalidArgument, naming `what`): fewer
// than 3 pairs, collinear (or coincident) world or ENU points, too few inliers, a residual above
// the limits (the message gives the RMS and the limit).
Expected<GeoAlignment> AlignToEnu(const std::vector<Eigen::Vector3d>& world, const std::vector<Eigen::Vector3d>& enu,
                                  const GeoAlignOptions& options, const std::string& what);

}  // namespace semslam::mvs
