#include "semslam/mvs/georef.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/LocalCartesian.hpp>

namespace semslam::mvs {
namespace {

constexpr double kGeoMaxAbsAltM = 1e5;

std::string GeoTrim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

std::vector<std::string> GeoSplitCommas(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(GeoTrim(field));
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

// A finite number filling the whole field.
bool GeoParseNumber(const std::string& field, double* value) {
  if (field.empty()) return false;
  char* end = nullptr;
  *value = std::strtod(field.c_str(), &end);
  return end == field.c_str() + field.size() && std::isfinite(*value);
}

// The three numbers of fields[first..first+2] as a GeoPoint; `where` prefixes the error.
Expected<GeoPoint> GeoPointFromFields(const std::vector<std::string>& fields, size_t first, const std::string& where) {
  static const char* const kNames[3] = {"lat", "lon", "alt"};
  double v[3];
  for (size_t k = 0; k < 3; ++k)
    if (!GeoParseNumber(fields[first + k], &v[k]))
      return InvalidArgument(where + ": " + kNames[k] + " '" + fields[first + k] + "' is not a finite number");
  if (std::abs(v[0]) > 90) return InvalidArgument(where + ": lat " + fields[first] + " is outside [-90, 90] deg");
  if (std::abs(v[1]) > 180)
    return InvalidArgument(where + ": lon " + fields[first + 1] + " is outside [-180, 180] deg");
  if (std::abs(v[2]) > kGeoMaxAbsAltM)
    return InvalidArgument(where + ": alt " + fields[first + 2] + " m is outside [-1e5, 1e5] m");
  return GeoPoint{v[0], v[1], v[2]};
}

bool GeoLooksLikeHeader(const std::vector<std::string>& fields) {
  if (fields.size() < 2) return false;
  double unused;
  std::string second = fields[1];
  std::transform(second.begin(), second.end(), second.begin(), [](unsigned char c) { return std::tolower(c); });
  return !GeoParseNumber(fields[1], &unused) && second.find("lat") != std::string::npos;
}

// Umeyama with scale on the columns of src / dst (3 x n).
Sim3d GeoUmeyama(const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst) {
  const Eigen::Matrix4d m = Eigen::umeyama(src, dst, true);
  const Eigen::Matrix3d sr = m.topLeftCorner<3, 3>();
  const double scale = std::cbrt(sr.determinant());
  return Sim3d(scale, Eigen::Quaterniond(sr / scale), m.topRightCorner<3, 1>());
}

// 2nd / 1st singular value of the centred points: 0 for collinear (or coincident) points.
double GeoSpreadRatio(const Eigen::Matrix3Xd& p) {
  if (p.cols() < 2) return 0;
  const Eigen::Matrix3Xd c = p.colwise() - p.rowwise().mean();
  const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::Matrix3Xd>(c).singularValues();
  return sv(0) > 0 ? sv(1) / sv(0) : 0;
}

Eigen::Matrix3Xd GeoColumns(const std::vector<Eigen::Vector3d>& p, const std::vector<size_t>& idx) {
  Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(idx.size()));
  for (size_t k = 0; k < idx.size(); ++k) m.col(static_cast<Eigen::Index>(k)) = p[idx[k]];
  return m;
}

std::vector<size_t> GeoInliers(const Sim3d& s, const std::vector<Eigen::Vector3d>& world,
                               const std::vector<Eigen::Vector3d>& enu, double threshold) {
  std::vector<size_t> in;
  for (size_t i = 0; i < world.size(); ++i)
    if ((s * world[i] - enu[i]).norm() <= threshold) in.push_back(i);
  return in;
}

// The 3-point samples: all of them when there are at most `iterations`, else random distinct triples.
std::vector<std::array<size_t, 3>> GeoSamples(size_t n, int iterations, uint64_t seed) {
  std::vector<std::array<size_t, 3>> samples;
  const double combos = static_cast<double>(n) * (n - 1) * (n - 2) / 6.0;
  if (combos <= iterations) {
    for (size_t a = 0; a < n; ++a)
      for (size_t b = a + 1; b < n; ++b)
        for (size_t c = b + 1; c < n; ++c) samples.push_back({a, b, c});
    return samples;
  }
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<size_t> pick(0, n - 1);
  while (samples.size() < static_cast<size_t>(iterations)) {
    const size_t a = pick(rng), b = pick(rng), c = pick(rng);
    if (a != b && b != c && a != c) samples.push_back({a, b, c});
  }
  return samples;
}

}  // namespace

Expected<std::vector<GeoFix>> ReadGeoFixes(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return Status(StatusCode::kNotFound, path.string() + ": cannot open the geo fix file");
  std::vector<GeoFix> fixes;
  std::set<std::string> names;
  std::string line;
  bool first_data_line = true;
  for (size_t number = 1; std::getline(in, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string trimmed = GeoTrim(line);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    const std::vector<std::string> fields = GeoSplitCommas(trimmed);
    const std::string where = path.string() + ":" + std::to_string(number);
    if (first_data_line && GeoLooksLikeHeader(fields)) {
      first_data_line = false;
      continue;
    }
    first_data_line = false;
    if (fields.size() != 4)
      return InvalidArgument(where + ": " + std::to_string(fields.size()) +
                             " column(s); expected 4 (name,lat,lon,alt)");
    if (fields[0].empty()) return InvalidArgument(where + ": empty name");
    if (!names.insert(fields[0]).second) return InvalidArgument(where + ": '" + fields[0] + "' appears twice");
    SEMSLAM_ASSIGN_OR_RETURN(const GeoPoint p, GeoPointFromFields(fields, 1, where));
    fixes.push_back({fields[0], p, number});
  }
  if (fixes.empty()) return InvalidArgument(path.string() + ": no fix (expected lines name,lat,lon,alt)");
  return fixes;
}

Expected<GeoPoint> ParseGeoPoint(const std::string& text, const std::string& what) {
  const std::vector<std::string> fields = GeoSplitCommas(GeoTrim(text));
  if (fields.size() != 3)
    return InvalidArgument(what + " '" + text + "': expected lat,lon,alt (degrees, degrees, metres)");
  return GeoPointFromFields(fields, 0, what);
}

Eigen::Vector3d GeodeticToEnu(const GeoPoint& origin, const GeoPoint& p) {
  const GeographicLib::LocalCartesian enu(origin.lat_deg, origin.lon_deg, origin.alt_m,
                                          GeographicLib::Geocentric::WGS84());
  Eigen::Vector3d x;
  enu.Forward(p.lat_deg, p.lon_deg, p.alt_m, x.x(), x.y(), x.z());
  return x;
}

GeoPoint EnuToGeodetic(const GeoPoint& origin, const Eigen::Vector3d& x) {
  const GeographicLib::LocalCartesian enu(origin.lat_deg, origin.lon_deg, origin.alt_m,
                                          GeographicLib::Geocentric::WGS84());
  GeoPoint p;
  enu.Reverse(x.x(), x.y(), x.z(), p.lat_deg, p.lon_deg, p.alt_m);
  return p;
}

// Geocentric::Forward's M rotates the local ENU axes at the point into ECEF.
Rigid3d EcefFromEnu(const GeoPoint& origin) {
  double X, Y, Z;
  std::vector<double> M(9);
  GeographicLib::Geocentric::WGS84().Forward(origin.lat_deg, origin.lon_deg, origin.alt_m, X, Y, Z, M);
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = M[static_cast<size_t>(i * 3 + j)];
  return Rigid3d(Eigen::Quaterniond(r), Eigen::Vector3d(X, Y, Z));
}

Status GeoAlignOptions::Check() const {
  if (!(inlier_threshold_m > 0)) return InvalidArgument("geo.inlier_threshold_m must be > 0");
  if (ransac_iterations < 1) return InvalidArgument("geo.ransac_iterations must be >= 1");
  if (!(max_rms_m > 0)) return InvalidArgument("geo.max_rms_m must be > 0");
  if (!(max_rms_ratio > 0)) return InvalidArgument("geo.max_rms_ratio must be > 0");
  if (!(min_inlier_ratio > 0 && min_inlier_ratio <= 1))
    return InvalidArgument("geo.min_inlier_ratio must be in (0, 1]");
  if (!(min_spread_ratio >= 0 && min_spread_ratio < 1))
    return InvalidArgument("geo.min_spread_ratio must be in [0, 1)");
  return Status::Ok();
}

Expected<GeoAlignment> AlignToEnu(const std::vector<Eigen::Vector3d>& world, const std::vector<Eigen::Vector3d>& enu,
                                  const GeoAlignOptions& o, const std::string& what) {
  SEMSLAM_RETURN_IF_ERROR(o.Check());
  const size_t n = world.size();
  if (enu.size() != n) return InvalidArgument(what + ": camera centres and fixes differ in number");
  if (n < 3)
    return InvalidArgument(what + ": " + std::to_string(n) + " image(s) with a fix; a Sim(3) needs at least 3");
  std::vector<size_t> all(n);
  for (size_t i = 0; i < n; ++i) all[i] = i;
  const Eigen::Matrix3Xd w_all = GeoColumns(world, all), e_all = GeoColumns(enu, all);
  if (GeoSpreadRatio(w_all) < o.min_spread_ratio || GeoSpreadRatio(e_all) < o.min_spread_ratio)
    return InvalidArgument(what + ": the " + std::to_string(n) +
                           " camera centres with a fix are collinear (or coincide); the rotation about their line "
                           "is undetermined (a Sim(3) needs 3 non-collinear fixes)");
  std::vector<size_t> best;
  for (const auto& t : GeoSamples(n, o.ransac_iterations, o.seed)) {
    const std::vector<size_t> idx{t[0], t[1], t[2]};
    const Eigen::Matrix3Xd ws = GeoColumns(world, idx), es = GeoColumns(enu, idx);
    if (GeoSpreadRatio(ws) < o.min_spread_ratio || GeoSpreadRatio(es) < o.min_spread_ratio) continue;
    std::vector<size_t> in = GeoInliers(GeoUmeyama(ws, es), world, enu, o.inlier_threshold_m);
    if (in.size() > best.size()) best = std::move(in);
  }
  GeoAlignment a;
  a.fixes = n;
  for (int round = 0; round < 2 && best.size() >= 3; ++round) {  // refit on the inliers, then once more
    a.enu_from_world = GeoUmeyama(GeoColumns(world, best), GeoColumns(enu, best));
    best = GeoInliers(a.enu_from_world, world, enu, o.inlier_threshold_m);
  }
  if (best.size() < 3 || static_cast<double>(best.size()) < o.min_inlier_ratio * static_cast<double>(n))
    return InvalidArgument(what + ": only " + std::to_string(best.size()) + " of " + std::to_string(n) +
                           " fixes agree with one Sim(3) within " + std::to_string(o.inlier_threshold_m) +
                           " m (geo.inlier_threshold_m): the fixes do not belong to these poses");
  a.inliers = best.size();
  a.inlier.assign(n, false);
  double sq = 0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (size_t i : best) mean += enu[i];
  mean /= static_cast<double>(best.size());
  double spread = 0;
  for (size_t i : best) {
    a.inlier[i] = true;
    const double r = (a.enu_from_world * world[i] - enu[i]).norm();
    sq += r * r;
    a.max_residual_m = std::max(a.max_residual_m, r);
    spread += (enu[i] - mean).squaredNorm();
  }
  a.rms_m = std::sqrt(sq / static_cast<double>(best.size()));
  spread = std::sqrt(spread / static_cast<double>(best.size()));
  if (a.rms_m > o.max_rms_m || a.rms_m > o.max_rms_ratio * spread) {
    std::ostringstream msg;
    msg << what << ": the Sim(3) from the camera centres to the fixes leaves an RMS residual of " << a.rms_m
        << " m over " << best.size() << " inliers (limits: geo.max_rms_m " << o.max_rms_m << " m, geo.max_rms_ratio "
        << o.max_rms_ratio << " of the fixes' " << spread << " m spread)";
    return InvalidArgument(msg.str());
  }
  return a;
}

}  // namespace semslam::mvs
