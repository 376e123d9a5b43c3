#include "semslam/io/trajectory_io.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <regex>
#include <sstream>

#include <spdlog/spdlog.h>

#include "number_format.h"
#include "semslam/core/file_util.h"

namespace semslam::io {
namespace fs = std::filesystem;
using internal::CountFields;
using internal::FirstFields;
using internal::FormatDouble;
using internal::NormalizeReadQuaternion;
using internal::TrimView;

namespace {

constexpr int64_t kDefaultFramePeriodNs = 33333333;  // "1/30 s": stamps follow FrameIndexToNs(i, 30) exactly

// Stamp of frame `index` (>= 0) for formats without stamps; an error naming `where` when the
// stamp would not fit int64 nanoseconds (FrameIndexToNs multiplies the index by 1e9).
Expected<int64_t> IndexStamp(int64_t index, const TrajectoryReadOptions& o, const std::string& where) {
  const int64_t max_index = o.frame_period_ns == kDefaultFramePeriodNs ? kMaxFrameNumber
                                                                      : kMaxAbsStampNs / o.frame_period_ns;
  if (index < 0 || index > max_index)
    return InvalidArgument(where + ": frame index " + std::to_string(index) +
                           " is out of range (its stamp index * frame period must lie in the stamp range)");
  if (o.frame_period_ns == kDefaultFramePeriodNs) return FrameIndexToNs(index, 30);
  return index * o.frame_period_ns;
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// A data line (comment stripped, trimmed, not empty) with its 1-based line number in the file.
struct DataLine {
  long line = 0;
  std::string_view text;
  size_t num_fields = 0;            // all fields of the line
  std::vector<std::string> tokens;  // the first min(num_fields, max_fields) of them
};

// The non-empty, non-comment lines of a text, one at a time ('#' starts a comment); `comma`
// splits on commas (fields trimmed) instead of whitespace. Only the first `max_fields` fields of
// a line are copied, so neither a huge file nor a huge line is tokenized as a whole.
class DataLines {
 public:
  DataLines(std::string_view text, bool comma, size_t max_fields)
      : cursor_(text), comma_(comma), max_fields_(max_fields) {}
  bool Next(DataLine* d) {
    std::string_view l;
    while (cursor_.Next(&l)) {
      const auto hash = l.find('#');
      if (hash != std::string_view::npos) l = l.substr(0, hash);
      l = TrimView(l);
      if (l.empty()) continue;
      d->line = cursor_.line();
      d->text = l;
      d->num_fields = CountFields(l, comma_);
      d->tokens = FirstFields(l, comma_, max_fields_);
      return true;
    }
    return false;
  }

 private:
  internal::LineCursor cursor_;
  bool comma_;
  size_t max_fields_;
};

Status NumberError(const fs::path& path, long line, const std::string& token, const std::string& field) {
  std::string what;
  double v;
  if (ParseDouble(token, &v, /*allow_non_finite=*/true))
    what = "value '" + token + "' of " + field + " is not finite (NaN or infinity)";
  else
    what = "expected a number for " + field + ", found '" + token + "'";
  return ParseError(path.string(), line, what);
}

// A stamp field that ParseSecondsToNs rejected (`rejected`): a finite number is outside the stamp
// range (its message says so), else not finite or no number.
Status StampError(const fs::path& path, long line, const std::string& token, const Status& rejected,
                  const std::string& expected) {
  double v;
  if (ParseDouble(token, &v)) return ParseError(path.string(), line, rejected.message());
  if (ParseDouble(token, &v, true) && !std::isfinite(v)) return NumberError(path, line, token, "timestamp");
  return ParseError(path.string(), line, "expected " + expected + ", found '" + token + "'");
}

Status ParseNumbers(const fs::path& path, const DataLine& d, size_t first, size_t count,
                    const std::vector<std::string>& names, double* out) {
  for (size_t k = 0; k < count; ++k) {
    const std::string& tok = d.tokens[first + k];
    if (!ParseDouble(tok, &out[k])) {
      const std::string field = k < names.size() ? names[k] : "value " + std::to_string(first + k + 1);
      return NumberError(path, d.line, tok, field);
    }
  }
  return Status::Ok();
}

Expected<Rigid3d> PoseFromQuaternion(const fs::path& path, long line, const Eigen::Vector3d& t,
                                     const Eigen::Quaterniond& q, double tol) {
  const double n = q.norm();
  if (!(std::abs(n - 1.0) <= tol)) {
    std::ostringstream ss;
    ss << "quaternion is not unit (norm " << n << ", allowed |norm - 1| <= " << tol << ")";
    return ParseError(path.string(), line, ss.str());
  }
  Rigid3d pose;
  pose.rotation = NormalizeReadQuaternion(q);
  pose.translation = t;
  return pose;
}

// Rotation block of a matrix read from text: must be a rotation up to print precision.
constexpr double kMaxOrthonormalityError = 1e-2;

Expected<Rigid3d> PoseFromMatrix(const fs::path& path, long line, const Eigen::Matrix4d& m, bool check_last_row) {
  if (check_last_row) {
    const Eigen::RowVector4d expected(0, 0, 0, 1);
    if ((m.row(3) - expected).cwiseAbs().maxCoeff() > 1e-6)
      return ParseError(path.string(), line, "last matrix row must be 0 0 0 1");
  }
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  const double err = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(err <= kMaxOrthonormalityError) || r.determinant() <= 0) {
    std::ostringstream ss;
    ss << "rotation block is not a rotation (|R^T R - I|max = " << err << ", det = " << r.determinant() << ")";
    return ParseError(path.string(), line, ss.str());
  }
  return Rigid3d::FromMatrix(m);
}

// Appends with file:line context for unsorted / duplicated stamps.
Status AppendChecked(const fs::path& path, long line, long* prev_line, int64_t t_ns, const Rigid3d& pose,
                     Trajectory* traj, DuplicateStamps duplicates = DuplicateStamps::kError) {
  if (duplicates != DuplicateStamps::kError && !traj->empty() && t_ns == traj->end_ns()) {
    const bool keep_last = duplicates == DuplicateStamps::kKeepLast;
    if (keep_last) {
      if (!(pose.rotation.coeffs().allFinite() && pose.translation.allFinite()))
        return ParseError(path.string(), line, "pose is not finite");
      traj->mutable_pose(traj->size() - 1) = pose;
    }
    spdlog::warn("{}:{}: duplicated stamp {} s (also at line {}): kept the {} line", path.string(), line,
                 FormatNsAsSeconds(t_ns), *prev_line, keep_last ? "later" : "earlier");
    if (keep_last) *prev_line = line;
    return Status::Ok();
  }
  if (!traj->empty() && t_ns <= traj->end_ns()) {
    const bool dup = t_ns == traj->end_ns();
    return ParseError(path.string(), line,
                      std::string(dup ? "duplicated" : "unsorted") + " stamp " + FormatNsAsSeconds(t_ns) +
                          " s (previous stamp " + FormatNsAsSeconds(traj->end_ns()) + " s at line " +
                          std::to_string(*prev_line) + "); stamps must be strictly increasing");
  }
  SEMSLAM_RETURN_IF_ERROR(traj->Append(t_ns, pose).WithContext(path.string() + ":" + std::to_string(line)));
  *prev_line = line;
  return Status::Ok();
}

Expected<Trajectory> ReadTum(const fs::path& path, const std::string& text, const TrajectoryReadOptions& o) {
  static const std::vector<std::string> kNames = {"tx", "ty", "tz", "qx", "qy", "qz", "qw"};
  Trajectory traj;
  long prev = 0;
  DataLines lines(text, false, 8);
  for (DataLine d; lines.Next(&d);) {
    if (d.num_fields != 8)
      return ParseError(path.string(), d.line,
                        "expected 8 numbers (t tx ty tz qx qy qz qw), found " + std::to_string(d.num_fields));
    auto t = ParseSecondsToNs(d.tokens[0]);
    if (!t.ok()) return StampError(path, d.line, d.tokens[0], t.status(), "a timestamp in seconds");
    double v[7];
    SEMSLAM_RETURN_IF_ERROR(ParseNumbers(path, d, 1, 7, kNames, v));
    SEMSLAM_ASSIGN_OR_RETURN(
        Rigid3d pose, PoseFromQuaternion(path, d.line, Eigen::Vector3d(v[0], v[1], v[2]),
                                         Eigen::Quaterniond(v[6], v[3], v[4], v[5]), o.max_quaternion_norm_error));
    SEMSLAM_RETURN_IF_ERROR(AppendChecked(path, d.line, &prev, *t, pose, &traj, o.duplicate_stamps));
  }
  if (traj.empty()) return ParseError(path.string(), 0, "no poses found (expected lines 't tx ty tz qx qy qz qw')");
  return traj;
}

Expected<Trajectory> ReadEuroc(const fs::path& path, const std::string& text, const TrajectoryReadOptions& o) {
  static const std::vector<std::string> kNames = {"p_x", "p_y", "p_z", "q_w", "q_x", "q_y", "q_z"};
  Trajectory traj;
  long prev = 0;
  bool first = true;
  DataLines lines(text, true, 8);
  for (DataLine d; lines.Next(&d);) {
    int64_t t_ns = 0;
    const bool stamp_ok = !d.tokens.empty() && ParseInt64(d.tokens[0], &t_ns);
    double number;
    if (first && !stamp_ok && !d.tokens.empty() && !ParseDouble(d.tokens[0], &number, true)) {
      // Header line without '#', e.g. "timestamp,p_x,...".
      first = false;
      continue;
    }
    first = false;
    if (d.num_fields < 8)
      return ParseError(path.string(), d.line,
                        "expected at least 8 comma-separated values (timestamp [ns],p_x,p_y,p_z,q_w,q_x,q_y,q_z), "
                        "found " +
                            std::to_string(d.num_fields));
    if (!stamp_ok)
      return ParseError(path.string(), d.line, "expected an integer timestamp in ns, found '" + d.tokens[0] + "'");
    if (auto in_range = ParseNanosecondStamp(d.tokens[0]); !in_range.ok())
      return ParseError(path.string(), d.line, in_range.status().message());
    double v[7];
    SEMSLAM_RETURN_IF_ERROR(ParseNumbers(path, d, 1, 7, kNames, v));
    // Extra columns (velocity, biases) must still be numbers.
    internal::FieldCursor extra(d.text, true);
    std::string_view field;
    for (size_t k = 0; extra.Next(&field); ++k) {
      double x;
      if (k >= 8 && !ParseDouble(std::string(field), &x))
        return NumberError(path, d.line, std::string(field), "column " + std::to_string(k + 1));
    }
    SEMSLAM_ASSIGN_OR_RETURN(
        Rigid3d pose, PoseFromQuaternion(path, d.line, Eigen::Vector3d(v[0], v[1], v[2]),
                                         Eigen::Quaterniond(v[3], v[4], v[5], v[6]), o.max_quaternion_norm_error));
    SEMSLAM_RETURN_IF_ERROR(AppendChecked(path, d.line, &prev, t_ns, pose, &traj, o.duplicate_stamps));
  }
  if (traj.empty()) return ParseError(path.string(), 0, "no poses found (expected EuRoC CSV rows)");
  return traj;
}

// Matrix rows: 12 (KITTI 3x4) or 16 (4x4) numbers per line.
Expected<std::vector<std::pair<long, Rigid3d>>> ReadMatrixRows(const fs::path& path, const std::string& text,
                                                               size_t count) {
  std::vector<std::pair<long, Rigid3d>> out;
  const std::string what = count == 12 ? "12 numbers (3x4 row-major matrix)" : "16 numbers (4x4 row-major matrix)";
  DataLines lines(text, false, count);
  for (DataLine d; lines.Next(&d);) {
    if (d.num_fields != count)
      return ParseError(path.string(), d.line, "expected " + what + ", found " + std::to_string(d.num_fields));
    double v[16];
    SEMSLAM_RETURN_IF_ERROR(ParseNumbers(path, d, 0, count, {}, v));
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    for (size_t k = 0; k < count; ++k) m(static_cast<int>(k / 4), static_cast<int>(k % 4)) = v[k];
    SEMSLAM_ASSIGN_OR_RETURN(Rigid3d pose, PoseFromMatrix(path, d.line, m, count == 16));
    out.emplace_back(d.line, pose);
  }
  if (out.empty()) return ParseError(path.string(), 0, "no poses found (expected " + what + " per line)");
  return out;
}

fs::path FindKittiTimes(const fs::path& path, const TrajectoryReadOptions& o) {
  if (!o.kitti_times.empty()) return o.kitti_times;
  std::error_code ec;
  const fs::path dir = path.parent_path();
  const fs::path named = dir / (path.stem().string() + "_times.txt");
  if (fs::is_regular_file(named, ec)) return named;
  const fs::path plain = dir / "times.txt";
  if (fs::is_regular_file(plain, ec) && plain.filename() != path.filename()) return plain;
  return {};
}

Expected<Trajectory> ReadKitti(const fs::path& path, const std::string& text, const TrajectoryReadOptions& o) {
  SEMSLAM_ASSIGN_OR_RETURN(auto rows, ReadMatrixRows(path, text, 12));
  std::vector<int64_t> stamps;
  std::vector<long> stamp_lines;
  const fs::path times = FindKittiTimes(path, o);
  if (!times.empty()) {
    SEMSLAM_ASSIGN_OR_RETURN(std::string ttext, ReadFileToString(times));
    DataLines lines(ttext, false, 1);
    for (DataLine d; lines.Next(&d);) {
      if (d.num_fields != 1)
        return ParseError(times.string(), d.line,
                          "expected 1 number (time in seconds), found " + std::to_string(d.num_fields));
      auto t = ParseSecondsToNs(d.tokens[0]);
      if (!t.ok()) return StampError(times, d.line, d.tokens[0], t.status(), "a time in seconds");
      stamps.push_back(*t);
      stamp_lines.push_back(d.line);
    }
    if (stamps.size() != rows.size())
      return InvalidArgument(times.string() + ": has " + std::to_string(stamps.size()) + " times but " + path.string() +
                             " has " + std::to_string(rows.size()) + " poses");
  } else {
    for (size_t i = 0; i < rows.size(); ++i) {
      SEMSLAM_ASSIGN_OR_RETURN(int64_t t, IndexStamp(static_cast<int64_t>(i), o, path.string()));
      stamps.push_back(t);
    }
  }
  Trajectory traj;
  long prev = 0;
  for (size_t i = 0; i < rows.size(); ++i)
    SEMSLAM_RETURN_IF_ERROR(AppendChecked(times.empty() ? path : times, times.empty() ? rows[i].first : stamp_lines[i],
                                          &prev, stamps[i], rows[i].second, &traj, o.duplicate_stamps));
  return traj;
}

Expected<Trajectory> ReadMatrixLines(const fs::path& path, const std::string& text, const TrajectoryReadOptions& o) {
  SEMSLAM_ASSIGN_OR_RETURN(auto rows, ReadMatrixRows(path, text, 16));
  Trajectory traj;
  for (size_t i = 0; i < rows.size(); ++i) {
    SEMSLAM_ASSIGN_OR_RETURN(int64_t t, IndexStamp(static_cast<int64_t>(i), o, path.string()));
    SEMSLAM_RETURN_IF_ERROR(traj.Append(t, rows[i].second));
  }
  return traj;
}

// frame-000123.pose.txt (7-Scenes, 3DMatch); also any "<prefix><digits>.pose.txt".
std::optional<int64_t> PoseFileIndex(const std::string& name) {
  static const std::regex kRe(R"(^(?:.*?)(\d+)\.pose\.txt$)");
  std::smatch m;
  if (!std::regex_match(name, m, kRe)) return std::nullopt;
  int64_t idx = 0;
  // Digits beyond int64: reported by IndexStamp as out of range, not skipped silently.
  if (!ParseInt64(m[1].str(), &idx)) return std::numeric_limits<int64_t>::max();
  return idx;
}

Expected<Rigid3d> ReadSinglePoseFile(const fs::path& file) {
  SEMSLAM_ASSIGN_OR_RETURN(std::string text, ReadFileToString(file));
  std::vector<double> values;
  long last_line = 0;
  DataLines lines(text, false, 17);  // one field past a 4x4 matrix is enough to reject the file
  for (DataLine d; lines.Next(&d);) {
    for (const auto& tok : d.tokens) {
      double v;
      if (!ParseDouble(tok, &v))
        return NumberError(file, d.line, tok, "matrix entry " + std::to_string(values.size() + 1));
      values.push_back(v);
      if (values.size() > 16) return ParseError(file.string(), d.line, "expected 16 numbers (4x4 matrix), found more");
    }
    last_line = d.line;
  }
  if (values.size() != 16)
    return ParseError(file.string(), last_line,
                      "expected 16 numbers (4x4 matrix), found " + std::to_string(values.size()));
  Eigen::Matrix4d m;
  for (int k = 0; k < 16; ++k) m(k / 4, k % 4) = values[static_cast<size_t>(k)];
  return PoseFromMatrix(file, last_line, m, true);
}

Expected<Trajectory> ReadPosePerFrame(const fs::path& dir, const TrajectoryReadOptions& o) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return NotFound(dir.string() + ": expected a folder of frame-XXXXXX.pose.txt files");
  std::vector<std::pair<int64_t, fs::path>> files;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (!entry.is_regular_file()) continue;
    auto idx = PoseFileIndex(entry.path().filename().string());
    if (idx) files.emplace_back(*idx, entry.path());
  }
  if (ec) return IoError(dir.string() + ": cannot list folder: " + ec.message());
  if (files.empty()) return NotFound(dir.string() + ": no frame-XXXXXX.pose.txt files in the folder");
  std::sort(files.begin(), files.end());
  Trajectory traj;
  for (size_t i = 0; i < files.size(); ++i) {
    if (i > 0 && files[i].first == files[i - 1].first)
      return InvalidArgument(files[i].second.string() + ": duplicated frame index " + std::to_string(files[i].first) +
                             " (also " + files[i - 1].second.filename().string() + ")");
    SEMSLAM_ASSIGN_OR_RETURN(Rigid3d pose, ReadSinglePoseFile(files[i].second));
    SEMSLAM_ASSIGN_OR_RETURN(int64_t t, IndexStamp(files[i].first, o, files[i].second.string()));
    SEMSLAM_RETURN_IF_ERROR(traj.Append(t, pose));
  }
  return traj;
}

Status CheckReadOptions(const TrajectoryReadOptions& o) {
  if (o.frame_period_ns <= 0) return InvalidArgument("frame_period_ns must be > 0");
  if (!(o.max_quaternion_norm_error >= 0)) return InvalidArgument("max_quaternion_norm_error must be >= 0");
  return Status::Ok();
}

}  // namespace

const char* TrajectoryFormatName(TrajectoryFormat f) {
  switch (f) {
    case TrajectoryFormat::kAuto:
      return "auto";
    case TrajectoryFormat::kTum:
      return "tum";
    case TrajectoryFormat::kEuroc:
      return "euroc";
    case TrajectoryFormat::kKitti:
      return "kitti";
    case TrajectoryFormat::kMatrixLines:
      return "matrix_lines";
    case TrajectoryFormat::kPosePerFrame:
      return "pose_per_frame";
  }
  return "unknown";
}

Expected<TrajectoryFormat> ParseTrajectoryFormat(const std::string& name) {
  const std::string n = Lower(Trim(name));
  if (n == "auto") return TrajectoryFormat::kAuto;
  if (n == "tum") return TrajectoryFormat::kTum;
  if (n == "euroc" || n == "asl" || n == "csv") return TrajectoryFormat::kEuroc;
  if (n == "kitti") return TrajectoryFormat::kKitti;
  if (n == "matrix_lines" || n == "matrix" || n == "replica") return TrajectoryFormat::kMatrixLines;
  if (n == "pose_per_frame" || n == "poses" || n == "7scenes" || n == "3dmatch") return TrajectoryFormat::kPosePerFrame;
  return InvalidArgument("unknown trajectory format '" + name +
                         "' (expected auto, tum, euroc, kitti, matrix_lines or pose_per_frame)");
}

Expected<TrajectoryFormat> DetectTrajectoryFormat(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return TrajectoryFormat::kPosePerFrame;
  if (!fs::exists(path, ec)) return NotFound(path.string() + ": trajectory file does not exist");
  // The first data line decides: read line by line up to it, never the whole file.
  std::ifstream in(path, std::ios::binary);
  if (!in) return IoError(path.string() + ": cannot open for reading: " + std::strerror(errno));
  std::string raw;
  for (long line_no = 1; std::getline(in, raw); ++line_no) {
    std::string_view l(raw);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    const auto hash = l.find('#');
    if (hash != std::string_view::npos) l = l.substr(0, hash);
    l = TrimView(l);
    if (l.empty()) continue;
    if (l.find(',') != std::string_view::npos) return TrajectoryFormat::kEuroc;
    const size_t n = CountFields(l, false);
    switch (n) {
      case 8:
        return TrajectoryFormat::kTum;
      case 12:
        return TrajectoryFormat::kKitti;
      case 16:
        return TrajectoryFormat::kMatrixLines;
      default:
        return ParseError(path.string(), line_no,
                          "cannot detect the trajectory format: expected 8 (TUM), 12 (KITTI) or 16 (4x4 matrix) "
                          "numbers per line or comma-separated EuRoC values, found " +
                              std::to_string(n) + " values");
    }
  }
  if (in.bad()) return IoError(path.string() + ": read failed");
  if (Lower(path.extension().string()) == ".csv") return TrajectoryFormat::kEuroc;
  return ParseError(path.string(), 0, "cannot detect the trajectory format: no data lines");
}

Expected<Trajectory> ReadTrajectory(const fs::path& path, const TrajectoryReadOptions& options) {
  SEMSLAM_RETURN_IF_ERROR(CheckReadOptions(options));
  TrajectoryFormat format = options.format;
  if (format == TrajectoryFormat::kAuto) {
    SEMSLAM_ASSIGN_OR_RETURN(format, DetectTrajectoryFormat(path));
  }
  if (format == TrajectoryFormat::kPosePerFrame) return ReadPosePerFrame(path, options);
  SEMSLAM_ASSIGN_OR_RETURN(std::string text, ReadFileToString(path));
  switch (format) {
    case TrajectoryFormat::kTum:
      return ReadTum(path, text, options);
    case TrajectoryFormat::kEuroc:
      return ReadEuroc(path, text, options);
    case TrajectoryFormat::kKitti:
      return ReadKitti(path, text, options);
    case TrajectoryFormat::kMatrixLines:
      return ReadMatrixLines(path, text, options);
    default:
      break;
  }
  return Internal("unhandled trajectory format");
}

namespace {

void AppendMatrixRow(std::string* out, const Eigen::Matrix4d& m, int rows) {
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < 4; ++c) {
      if (r > 0 || c > 0) out->push_back(' ');
      *out += FormatDouble(m(r, c));
    }
  out->push_back('\n');
}

}  // namespace

Status WriteTrajectory(const fs::path& path, const Trajectory& trajectory, const TrajectoryWriteOptions& options) {
  if (options.stamp_decimals < 0 || options.stamp_decimals > 9)
    return InvalidArgument("stamp_decimals must be in [0, 9], got " + std::to_string(options.stamp_decimals));
  std::string out;
  switch (options.format) {
    case TrajectoryFormat::kTum:
      out = "# timestamp tx ty tz qx qy qz qw\n";
      for (size_t i = 0; i < trajectory.size(); ++i) {
        const Rigid3d& p = trajectory.pose(i);
        out += FormatNsAsSeconds(trajectory.stamp(i), options.stamp_decimals);
        for (double v : {p.translation.x(), p.translation.y(), p.translation.z(), p.rotation.x(), p.rotation.y(),
                         p.rotation.z(), p.rotation.w()})
          out += " " + FormatDouble(v);
        out.push_back('\n');
      }
      return AtomicWriteString(path, out);
    case TrajectoryFormat::kEuroc:
      out = "#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z []\n";
      for (size_t i = 0; i < trajectory.size(); ++i) {
        const Rigid3d& p = trajectory.pose(i);
        out += std::to_string(trajectory.stamp(i));
        for (double v : {p.translation.x(), p.translation.y(), p.translation.z(), p.rotation.w(), p.rotation.x(),
                         p.rotation.y(), p.rotation.z()})
          out += "," + FormatDouble(v);
        out.push_back('\n');
      }
      return AtomicWriteString(path, out);
    case TrajectoryFormat::kKitti: {
      for (size_t i = 0; i < trajectory.size(); ++i) AppendMatrixRow(&out, trajectory.pose(i).ToMatrix(), 3);
      if (!options.kitti_times.empty()) {
        std::string times;
        for (int64_t t : trajectory.stamps()) times += FormatNsAsSeconds(t, 9) + "\n";
        SEMSLAM_RETURN_IF_ERROR(AtomicWriteString(options.kitti_times, times));
      }
      return AtomicWriteString(path, out);
    }
    case TrajectoryFormat::kMatrixLines:
      for (size_t i = 0; i < trajectory.size(); ++i) AppendMatrixRow(&out, trajectory.pose(i).ToMatrix(), 4);
      return AtomicWriteString(path, out);
    case TrajectoryFormat::kPosePerFrame: {
      // Frame index from the stamp by the 1/30 s rule (the inverse of FrameIndexToNs).
      SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(path));
      for (size_t i = 0; i < trajectory.size(); ++i) {
        const int64_t t = trajectory.stamp(i);
        const int64_t index = (t * 30 + 500000000LL) / 1000000000LL;
        if (t < 0 || FrameIndexToNs(index, 30) != t)
          return InvalidArgument("cannot write " + path.string() + " as one pose file per frame: stamp " +
                                 FormatNsAsSeconds(t) + " s is not a frame stamp N/30 s (N >= 0)");
        char name[64];
        std::snprintf(name, sizeof(name), "frame-%06lld.pose.txt", static_cast<long long>(index));
        const Eigen::Matrix4d m = trajectory.pose(i).ToMatrix();
        std::string text;
        for (int r = 0; r < 4; ++r) {
          for (int c = 0; c < 4; ++c) text += (c > 0 ? " " : "") + FormatDouble(m(r, c));
          text += "\n";
        }
        SEMSLAM_RETURN_IF_ERROR(AtomicWriteString(path / name, text));
      }
      return Status::Ok();
    }
    case TrajectoryFormat::kAuto:
      break;
  }
  return InvalidArgument(
      "cannot write a trajectory with format 'auto': choose tum, euroc, kitti, matrix_lines or "
      "pose_per_frame");
}

}  // namespace semslam::io
