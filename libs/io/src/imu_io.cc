#include "semslam/io/imu_io.h"

#include <cmath>

#include "number_format.h"
#include "semslam/core/file_util.h"
#include "semslam/core/trajectory.h"

namespace semslam::io {
namespace fs = std::filesystem;

Expected<ImuSamples> ReadImuCsv(const fs::path& path) {
  SEMSLAM_ASSIGN_OR_RETURN(std::string text, ReadFileToString(path));
  static const char* kNames[] = {"w_x", "w_y", "w_z", "a_x", "a_y", "a_z"};
  const std::string file = path.string();
  ImuSamples out;
  // One line at a time; of a line only its first 7 fields are copied (the rest are counted).
  internal::LineCursor lines(text);
  long prev_line = 0;
  bool first_data = true;
  for (std::string_view raw; lines.Next(&raw);) {
    const long ln = lines.line();
    const std::string_view line = internal::TrimView(raw);
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> f = internal::FirstFields(line, /*comma=*/true, 7, /*keep_trailing_empty=*/true);
    double probe;
    if (first_data && !f.empty() && !ParseDouble(f[0], &probe, true)) {  // header without '#'
      first_data = false;
      continue;
    }
    first_data = false;
    const size_t num_fields = internal::CountFields(line, /*comma=*/true, /*keep_trailing_empty=*/true);
    if (num_fields != 7)
      return ParseError(file, ln,
                        "expected 7 comma-separated values (timestamp [ns], w_x, w_y, w_z, a_x, a_y, a_z), found " +
                            std::to_string(num_fields));
    ImuSample s;
    auto stamp = ParseNanosecondStamp(f[0]);
    if (!stamp.ok()) return ParseError(file, ln, stamp.status().message());
    s.t_ns = *stamp;
    double v[6];
    for (int k = 0; k < 6; ++k) {
      if (!ParseDouble(f[static_cast<size_t>(k + 1)], &v[k])) {
        double x;
        const bool nonfinite = ParseDouble(f[static_cast<size_t>(k + 1)], &x, true);
        return ParseError(file, ln,
                          std::string(nonfinite ? "non-finite value for " : "expected a number for ") + kNames[k] +
                              ", found '" + f[static_cast<size_t>(k + 1)] + "'");
      }
    }
    s.gyro_rad_s = Eigen::Vector3d(v[0], v[1], v[2]);
    s.accel_m_s2 = Eigen::Vector3d(v[3], v[4], v[5]);
    if (!out.empty() && s.t_ns <= out.back().t_ns)
      return ParseError(file, ln,
                        std::string(s.t_ns == out.back().t_ns ? "duplicated" : "unsorted") + " stamp " +
                            std::to_string(s.t_ns) + " ns (previous " + std::to_string(out.back().t_ns) +
                            " ns at line " + std::to_string(prev_line) + ")");
    prev_line = ln;
    out.push_back(s);
  }
  if (out.empty()) return ParseError(file, 0, "no IMU samples found");
  return out;
}

Status WriteImuCsv(const fs::path& path, const ImuSamples& samples) {
  std::string out =
      "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],"
      "a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n";
  for (size_t i = 0; i < samples.size(); ++i) {
    const ImuSample& s = samples[i];
    if (i > 0 && s.t_ns <= samples[i - 1].t_ns)
      return InvalidArgument("cannot write " + path.string() + ": IMU stamps must be strictly increasing (sample " +
                             std::to_string(i) + ")");
    if (!s.gyro_rad_s.allFinite() || !s.accel_m_s2.allFinite())
      return InvalidArgument("cannot write " + path.string() + ": sample " + std::to_string(i) + " is not finite");
    out += std::to_string(s.t_ns);
    for (int k = 0; k < 3; ++k) out += "," + internal::FormatDouble(s.gyro_rad_s[k]);
    for (int k = 0; k < 3; ++k) out += "," + internal::FormatDouble(s.accel_m_s2[k]);
    out += "\n";
  }
  return AtomicWriteString(path, out);
}

}  // namespace semslam::io
