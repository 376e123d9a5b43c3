// The readers' shared text helpers (stamped lists, number files, severities, option checks):
// nothing here decodes an image, so libs/datasets' ground-truth path (ReadGroundTruth) links no
// image codecs. Finalize and the FrameSource that decodes frames are in spec_source.cc.
#include "spec_source.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "semslam/core/file_util.h"

namespace semslam::datasets {

const char* SeverityName(Severity s) {
  switch (s) {
    case Severity::kInfo:
      return "info";
    case Severity::kWarning:
      return "warning";
    case Severity::kError:
      return "error";
  }
  return "unknown";
}

Status OpenOptions::Check() const {
  // Tolerances and offsets are bounded so that a stamp (core's stamp range) plus or minus one of
  // them stays within int64.
  if (!(max_time_diff_s >= 0.0 && max_time_diff_s <= kMaxTimeToleranceS))
    return InvalidArgument("max_time_diff_s must be in [0, 1e6] s, got " + std::to_string(max_time_diff_s));
  if (!(std::fabs(time_offset_s) <= kMaxTimeToleranceS))
    return InvalidArgument("time_offset_s must be in [-1e6, 1e6] s, got " + std::to_string(time_offset_s));
  if (!(max_gt_gap_s >= 0.0 && max_gt_gap_s <= kMaxTimeToleranceS))
    return InvalidArgument("max_gt_gap_s must be in [0, 1e6] s, got " + std::to_string(max_gt_gap_s));
  const auto layouts = SupportedLayouts();
  if (layout != "auto" && std::find(layouts.begin(), layouts.end(), layout) == layouts.end()) {
    std::string all;
    for (const auto& l : layouts) all += (all.empty() ? "" : ", ") + l;
    return InvalidArgument("unknown layout '" + layout + "' (expected auto or one of: " + all + ")");
  }
  return Status::Ok();
}

namespace internal {
namespace fs = std::filesystem;

int64_t FrameNumberStamp(int64_t n) { return FrameIndexToNs(n, 30); }

Expected<int64_t> ParseFrameNumber(const std::string& digits, const fs::path& file) {
  int64_t n = 0;
  if (!ParseInt64(digits, &n) || n < 0 || n > kMaxFrameNumber)
    return InvalidArgument(file.string() + ": frame number " + digits + " is out of range (at most " +
                           std::to_string(kMaxFrameNumber) + ", so that its stamp n / 30 s lies in the stamp range)");
  return n;
}

std::string LowerCase(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool HasFrameFiles7Scenes(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return false;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("frame-", 0) == 0 && n.find(".color.") != std::string::npos) return true;
  }
  return false;
}

const char* FrameFileProblemCode(const Status& status) {
  switch (status.code()) {
    case StatusCode::kInvalidArgument:
      return "depth_format";
    case StatusCode::kFailedPrecondition:
      return "resolution_mismatch";
    default:
      return "unreadable_file";
  }
}

double MedianIntervalSeconds(const std::vector<int64_t>& stamps) {
  // Every reader keeps stamps in core's stamp range, so a difference of two fits int64 (a stamp of
  // -2^63 ns once overflowed it here: fuzz_dataset_tum).
  std::vector<int64_t> d;
  for (size_t i = 1; i < stamps.size(); ++i)
    if (stamps[i] > stamps[i - 1]) d.push_back(stamps[i] - stamps[i - 1]);
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return static_cast<double>(d[d.size() / 2]) * 1e-9;
}

Expected<std::vector<StampedEntry>> ReadStampedList(const fs::path& path, size_t min_fields, SourceSpec* spec) {
  std::ifstream in(path);
  if (!in) return NotFound(path.string() + ": cannot open the file list");
  std::vector<StampedEntry> out;
  std::string line;
  long n = 0;
  size_t ns_like = 0;
  while (std::getline(in, line)) {
    ++n;
    const std::string t = Trim(line);
    if (t.empty() || t[0] == '#') continue;
    auto tok = SplitWhitespace(t);
    if (tok.size() < 1 + min_fields)
      return ParseError(path.string(), n,
                        "expected a stamp and " + std::to_string(min_fields) + " field(s), found " +
                            std::to_string(tok.size()) + " token(s)");
    // An integer stamp of 12+ digits (above 1e11 s, year 5138) is a nanosecond count written
    // where seconds belong: kept as nanoseconds, and reported.
    int64_t t_ns = 0;
    if (tok[0].find('.') == std::string::npos && tok[0].size() >= 12 && ParseInt64(tok[0], &t_ns)) {
      auto ns = ParseNanosecondStamp(tok[0]);
      if (!ns.ok()) return ParseError(path.string(), n, ns.status().message());
      ++ns_like;
    } else {
      auto stamp = ParseSecondsToNs(tok[0]);
      if (!stamp.ok()) {
        double v = 0;
        if (ParseDouble(tok[0], &v)) return ParseError(path.string(), n, stamp.status().message());
        return ParseError(path.string(), n, "expected a stamp in seconds, found '" + tok[0] + "'");
      }
      t_ns = *stamp;
    }
    StampedEntry e;
    e.t_ns = t_ns;
    e.stamp_text = tok[0];
    e.fields.assign(tok.begin() + 1, tok.end());
    e.line = n;
    out.push_back(std::move(e));
  }
  if (ns_like > 0 && ns_like * 2 >= out.size()) {
    spec->Add(Severity::kError, "stamp_units",
              path.string() + ": stamps such as '" + out.front().stamp_text +
                  "' look like nanoseconds, but this file holds seconds (TUM convention); write them as seconds "
                  "(read here as nanoseconds)");
  }
  return out;
}

bool CheckFiniteNumbers(const fs::path& path, SourceSpec* spec, const std::string& what) {
  std::ifstream in(path);
  if (!in) return true;  // reported by the reader
  std::string line;
  long n = 0;
  std::vector<long> bad;
  while (std::getline(in, line)) {
    ++n;
    const std::string t = Trim(line);
    if (t.empty() || t[0] == '#') continue;
    std::vector<std::string> tok = SplitWhitespace(t);
    if (tok.size() == 1) tok = SplitString(t, ',');
    for (const auto& s : tok) {
      double v;
      if (ParseDouble(Trim(s), &v, /*allow_non_finite=*/true) && !std::isfinite(v)) {
        bad.push_back(n);
        break;
      }
    }
  }
  if (bad.empty()) return true;
  std::string lines;
  for (size_t i = 0; i < bad.size() && i < 5; ++i) lines += (i ? ", " : "") + std::to_string(bad[i]);
  if (bad.size() > 5) lines += ", ...";
  spec->Add(Severity::kError, "gt_non_finite",
            path.string() + ":" + std::to_string(bad.front()) + ": " + what + " has " + std::to_string(bad.size()) +
                " pose(s) with NaN/inf (lines " + lines + ")");
  return false;
}

std::string RigidTransformProblem(const Eigen::Matrix4d& m, std::string* code) {
  *code = "gt_not_rigid";
  if (!m.allFinite()) {
    *code = "gt_non_finite";
    return "pose holds NaN/inf";
  }
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  const double err = (R * R.transpose() - Eigen::Matrix3d::Identity()).norm();
  char buf[160];
  if (!(err <= kRigidTolerance)) {
    std::snprintf(buf, sizeof(buf), "rotation is not orthonormal (|R R^T - I| = %.3g, tolerance %g)", err,
                  kRigidTolerance);
    return buf;
  }
  if (R.determinant() < 0) return "rotation has determinant -1 (a reflection)";
  if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-6) return "last row is not 0 0 0 1";
  return "";
}

bool CheckRigidMatrixLines(const fs::path& path, SourceSpec* spec) {
  std::ifstream in(path);
  if (!in) return true;  // reported by the reader
  std::string line;
  long n = 0;
  while (std::getline(in, line)) {
    ++n;
    const std::vector<std::string> tok = SplitWhitespace(line);
    if (tok.size() != 16) continue;  // comments, blank lines; other shapes are the reader's error
    Eigen::Matrix4d m;
    bool numbers = true;
    for (int k = 0; k < 16 && numbers; ++k) numbers = ParseDouble(tok[k], &m(k / 4, k % 4), true);
    std::string code;
    const std::string problem = numbers ? RigidTransformProblem(m, &code) : "";
    if (!problem.empty()) {
      spec->Add(Severity::kError, code,
                path.string() + ":" + std::to_string(n) + ": " + problem +
                    ", expected a finite rigid 4x4 camera-to-world matrix");
      return false;
    }
  }
  return true;
}

Expected<std::vector<double>> ReadNumbers(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return NotFound(path.string() + ": cannot open");
  std::vector<double> v;
  std::string line;
  long n = 0;
  while (std::getline(in, line)) {
    ++n;
    for (const auto& tok : SplitWhitespace(line)) {
      double x;
      if (!ParseDouble(tok, &x, /*allow_non_finite=*/true))
        return ParseError(path.string(), n, "expected a number, found '" + tok + "'");
      v.push_back(x);
    }
  }
  return v;
}

}  // namespace internal
}  // namespace semslam::datasets
