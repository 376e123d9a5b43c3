// Calibrated image sets without depth, the classic multi-view stereo benchmarks: Middlebury
// multi-view (`middlebury_mview`: one "<set>_par.txt" of K R t per image) and Strecha's dense MVS
// sets (`strecha`: one "<image>.camera" file per image). Frames are the images in the order of
// the camera file (Middlebury) or by file name (Strecha), numbered 0..n-1 (t = k / 30 s); the
// cameras are the ground truth. One pinhole camera for all images (both sets share one K); other
// intrinsics per image, distortion or a size other than the file states is an error naming the
// file and line. docs/datasets.md.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "semslam/core/file_util.h"
#include "spec_source.h"

namespace semslam::datasets::internal {
namespace fs = std::filesystem;

namespace {

// A camera file is small: anything larger is not one (and is not read into memory).
constexpr uintmax_t kCalibViewsMaxFileBytes = 16u << 20;
constexpr size_t kCalibViewsMaxImages = 100000;

Expected<std::vector<std::string>> CalibViewsReadLines(const fs::path& path) {
  std::error_code ec;
  const uintmax_t size = fs::file_size(path, ec);
  if (ec) return NotFound(path.string() + ": cannot read (" + ec.message() + ")");
  if (size > kCalibViewsMaxFileBytes)
    return ParseError(path.string(), 0,
                      "is " + std::to_string(size) + " bytes, more than a camera file holds (at most " +
                          std::to_string(kCalibViewsMaxFileBytes) + ")");
  SEMSLAM_ASSIGN_OR_RETURN(const std::string text, ReadFileToString(path));
  std::vector<std::string> lines = SplitString(text, '\n');
  for (std::string& l : lines)
    if (!l.empty() && l.back() == '\r') l.pop_back();
  return lines;
}

// The numbers of tokens [first, first + count) of a line; an error naming file:line otherwise.
Status CalibViewsNumbers(const fs::path& path, long line, const std::vector<std::string>& tok, size_t first,
                         size_t count, std::vector<double>* out) {
  if (tok.size() < first + count)
    return ParseError(path.string(), line,
                      "expected " + std::to_string(first + count) + " fields, found " + std::to_string(tok.size()));
  out->resize(count);
  for (size_t k = 0; k < count; ++k)
    if (!ParseDouble(tok[first + k], &(*out)[k]))
      return ParseError(path.string(), line, "expected a finite number, found '" + tok[first + k] + "'");
  return Status::Ok();
}

// K as [fx 0 cx; 0 fy cy; 0 0 1] with fx, fy > 0 (row-major 9 numbers), else an error.
Expected<Camera> CalibViewsIntrinsics(const fs::path& path, long line, const std::vector<double>& k) {
  if (!(k[0] > 0 && k[4] > 0) || k[3] != 0 || k[6] != 0 || k[7] != 0 || k[8] != 1)
    return ParseError(path.string(), line, "expected K = [fx s cx; 0 fy cy; 0 0 1] with fx, fy > 0");
  if (k[1] != 0) return ParseError(path.string(), line, "K has a skew term; only pinhole cameras without skew are read");
  return Camera::Pinhole(0, 0, k[0], k[4], k[2], k[5]);
}

bool CalibViewsSameIntrinsics(const Camera& a, const Camera& b) {
  return a.fx == b.fx && a.fy == b.fy && a.cx == b.cx && a.cy == b.cy;
}

// The camera-to-world pose of R (3x3 row-major) and t, as world_from_cam; `world_to_cam`: x ~ K
// (R X + t) (Middlebury), else R is camera-to-world and t the centre (Strecha). A rotation that
// is not orthonormal is an error naming file:line.
Expected<Rigid3d> CalibViewsPose(const fs::path& path, long line, const std::vector<double>& r,
                                 const std::vector<double>& t, bool world_to_cam) {
  Eigen::Matrix3d rm;
  for (int k = 0; k < 9; ++k) rm(k / 3, k % 3) = r[static_cast<size_t>(k)];
  const Eigen::Vector3d tv(t[0], t[1], t[2]);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) = world_to_cam ? Eigen::Matrix3d(rm.transpose()) : rm;
  m.block<3, 1>(0, 3) = world_to_cam ? Eigen::Vector3d(-rm.transpose() * tv) : tv;
  std::string code;
  const std::string problem = RigidTransformProblem(m, &code);
  if (!problem.empty()) return ParseError(path.string(), line, problem + " (expected a rotation matrix)");
  return Rigid3d::FromMatrix(m);
}

Status CalibViewsFinish(SourceSpec* spec, const std::vector<Rigid3d>& poses) {
  std::vector<StampedPose> stamped;
  for (size_t i = 0; i < poses.size(); ++i) {
    spec->frame_gt.emplace_back(poses[i]);
    stamped.push_back({spec->frames[i].t_ns, poses[i]});
  }
  SEMSLAM_ASSIGN_OR_RETURN(Trajectory t, Trajectory::FromUnsorted(std::move(stamped)));
  spec->gt = std::move(t);
  spec->has_depth = false;
  return Status::Ok();
}

}  // namespace

fs::path FindMiddleburyParFile(const fs::path& dir) {
  std::error_code ec;
  std::vector<fs::path> found;
  if (!fs::is_directory(dir, ec)) return {};
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.size() > 8 && n.compare(n.size() - 8, 8, "_par.txt") == 0 && e.is_regular_file(ec)) found.push_back(e.path());
  }
  return found.size() == 1 ? found.front() : fs::path();
}

fs::path FindStrechaCameraDir(const fs::path& dir) {
  std::error_code ec;
  for (const fs::path& d : {dir / "gt_dense_cameras", dir}) {
    if (!fs::is_directory(d, ec)) continue;
    for (const auto& e : fs::directory_iterator(d, ec))
      if (e.path().extension() == ".camera") return d;
  }
  return {};
}

// "<n>" then n lines "name k11 .. k33 r11 .. r33 t1 t2 t3" (21 numbers); x ~ K (R X + t).
Status LoadMiddleburyMview(const fs::path& root, const OpenOptions&, SourceSpec* spec) {
  spec->layout = "middlebury_mview";
  spec->root = root;
  const fs::path par = FindMiddleburyParFile(root);
  if (par.empty()) return NotFound(root.string() + ": no single <name>_par.txt (Middlebury multi-view layout)");
  SEMSLAM_ASSIGN_OR_RETURN(const std::vector<std::string> lines, CalibViewsReadLines(par));
  long line = 0, last = 0;  // last: the last non-empty line
  size_t count = 0;
  bool have_count = false;
  std::vector<Rigid3d> poses;
  std::vector<double> k, r, t;
  for (const std::string& text : lines) {
    ++line;
    const std::vector<std::string> tok = SplitWhitespace(text);
    if (tok.empty()) continue;
    last = line;
    if (!have_count) {
      int64_t n = 0;
      if (tok.size() != 1 || !ParseInt64(tok[0], &n) || n < 1 || n > static_cast<int64_t>(kCalibViewsMaxImages))
        return ParseError(par.string(), line, "expected the number of images (1 to 100000) on the first line");
      count = static_cast<size_t>(n);
      have_count = true;
      continue;
    }
    if (spec->frames.size() == count)
      return ParseError(par.string(), line, "more image lines than the " + std::to_string(count) + " announced");
    if (tok.size() != 22)
      return ParseError(par.string(), line,
                        "expected 'name k11..k33 r11..r33 t1 t2 t3' (22 fields), found " + std::to_string(tok.size()));
    SEMSLAM_RETURN_IF_ERROR(CalibViewsNumbers(par, line, tok, 1, 9, &k));
    SEMSLAM_RETURN_IF_ERROR(CalibViewsNumbers(par, line, tok, 10, 9, &r));
    SEMSLAM_RETURN_IF_ERROR(CalibViewsNumbers(par, line, tok, 19, 3, &t));
    SEMSLAM_ASSIGN_OR_RETURN(const Camera cam, CalibViewsIntrinsics(par, line, k));
    if (spec->frames.empty()) spec->camera = cam;
    else if (!CalibViewsSameIntrinsics(cam, spec->camera))
      return ParseError(par.string(), line, "intrinsics differ from the first image's (one camera per set is read)");
    SEMSLAM_ASSIGN_OR_RETURN(const Rigid3d pose, CalibViewsPose(par, line, r, t, true));
    const fs::path image = root / tok[0];
    if (tok[0].find('/') != std::string::npos || tok[0].find('\\') != std::string::npos || tok[0] == "..")
      return ParseError(par.string(), line, "image name '" + tok[0] + "' is not a file name in " + root.string());
    const size_t i = spec->frames.size();
    spec->frames.push_back({FrameNumberStamp(static_cast<int64_t>(i)), image.stem().string(), image, {}, {}});
    poses.push_back(pose);
  }
  if (!have_count || spec->frames.size() != count)
    return ParseError(par.string(), last,
                      "announces " + std::to_string(count) + " images, holds " + std::to_string(spec->frames.size()));
  return CalibViewsFinish(spec, poses);
}

// Per image NAME a camera file NAME.camera (in gt_dense_cameras/ or beside the images): K (3
// lines), distortion (1 line, must be 0), R camera-to-world (3 lines), the centre C (1 line),
// "width height" (1 line). Images in images/ (else beside the camera files).
Status LoadStrecha(const fs::path& root, const OpenOptions&, SourceSpec* spec) {
  spec->layout = "strecha";
  spec->root = root;
  const fs::path cdir = FindStrechaCameraDir(root);
  if (cdir.empty()) return NotFound(root.string() + ": no <image>.camera files (Strecha layout)");
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(cdir, ec))
    if (e.path().extension() == ".camera") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.size() > kCalibViewsMaxImages) return InvalidArgument(cdir.string() + ": more than 100000 camera files");
  const fs::path idir = fs::is_directory(root / "images", ec) ? root / "images" : cdir;
  std::vector<Rigid3d> poses;
  std::vector<double> k(9), row, r(9), c;
  for (const fs::path& f : files) {
    SEMSLAM_ASSIGN_OR_RETURN(const std::vector<std::string> lines, CalibViewsReadLines(f));
    std::vector<std::vector<std::string>> rows;
    std::vector<long> at;
    for (size_t n = 0; n < lines.size(); ++n) {
      std::vector<std::string> tok = SplitWhitespace(lines[n]);
      if (!tok.empty()) rows.push_back(std::move(tok)), at.push_back(static_cast<long>(n + 1));
    }
    if (rows.size() != 9)
      return ParseError(f.string(), rows.empty() ? 0 : at.back(),
                        "expected 9 lines (K, distortion, R, C, width height), found " + std::to_string(rows.size()));
    for (int i = 0; i < 3; ++i) {
      SEMSLAM_RETURN_IF_ERROR(CalibViewsNumbers(f, at[static_cast<size_t>(i)], rows[static_cast<size_t>(i)], 0, 3, &row));
      std::copy(row.begin(), row.end(), k.begin() + 3 * i);
      SEMSLAM_RETURN_IF_ERROR(CalibViewsNumbers(f, at[static_cast<size_t>(i + 4)], rows[static_cast<size_t>(i + 4)], 0, 3, &row));
      std::copy(row.begin(), row.end(), r.begin() + 3 * i);
    }
    SEMSLAM_RETURN_IF_ERROR(CalibViewsNumbers(f, at[3], rows[3], 0, rows[3].size(), &row));
    for (const double d : row)
      if (d != 0) return ParseError(f.string(), at[3], "non-zero distortion: undistort the images first");
    SEMSLAM_RETURN_IF_ERROR(CalibViewsNumbers(f, at[7], rows[7], 0, 3, &c));
    std::vector<double> wh;
    SEMSLAM_RETURN_IF_ERROR(CalibViewsNumbers(f, at[8], rows[8], 0, 2, &wh));
    if (!(wh[0] >= 1 && wh[1] >= 1 && wh[0] <= 1e6 && wh[1] <= 1e6 && wh[0] == std::floor(wh[0]) &&
          wh[1] == std::floor(wh[1])))
      return ParseError(f.string(), at[8], "expected the image width and height (positive integers)");
    SEMSLAM_ASSIGN_OR_RETURN(Camera cam, CalibViewsIntrinsics(f, at[0], k));
    cam.width = static_cast<int>(wh[0]);
    cam.height = static_cast<int>(wh[1]);
    if (spec->frames.empty()) spec->camera = cam;
    else if (!CalibViewsSameIntrinsics(cam, spec->camera) || cam.width != spec->camera.width ||
             cam.height != spec->camera.height)
      return ParseError(f.string(), at[0], "intrinsics or size differ from the first camera's (one camera per set is read)");
    SEMSLAM_ASSIGN_OR_RETURN(const Rigid3d pose, CalibViewsPose(f, at[4], r, c, false));
    const fs::path image = idir / f.stem();  // "0000.jpg.camera" -> "0000.jpg"
    const size_t i = spec->frames.size();
    spec->frames.push_back({FrameNumberStamp(static_cast<int64_t>(i)), image.stem().string(), image, {}, {}});
    poses.push_back(pose);
  }
  return CalibViewsFinish(spec, poses);
}

}  // namespace semslam::datasets::internal
