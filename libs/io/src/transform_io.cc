#include "semslam/io/transform_io.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "semslam/core/file_util.h"

namespace semslam::io {

Status CheckSimilarity(const Eigen::Matrix4d& m, double* scale) {
  if (!m.allFinite()) return InvalidArgument("transform has non-finite entries");
  if (std::abs(m(3, 0)) > 1e-9 || std::abs(m(3, 1)) > 1e-9 || std::abs(m(3, 2)) > 1e-9 ||
      std::abs(m(3, 3) - 1.0) > 1e-9)
    return InvalidArgument("transform's last row must be 0 0 0 1");
  const Eigen::Matrix3d a = m.topLeftCorner<3, 3>();
  const double det = a.determinant();
  if (!(det > 0))
    return InvalidArgument("transform's 3x3 block has determinant " + std::to_string(det) +
                           " (a reflection or singular), expected scale * rotation");
  const double s = std::cbrt(det);
  const Eigen::Matrix3d r = a / s;
  const double err = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (err > 1e-4)
    return InvalidArgument("transform's 3x3 block is not a scaled rotation (|R^T R - I| = " + std::to_string(err) +
                           "); only rigid and Sim(3) transforms are accepted");
  if (scale != nullptr) *scale = s;
  return Status::Ok();
}

Expected<Eigen::Matrix4d> ReadTransformFile(const std::filesystem::path& path) {
  SEMSLAM_ASSIGN_OR_RETURN(const std::string text, ReadFileToString(path));
  std::vector<double> values;
  const std::vector<std::string> lines = SplitString(text, '\n');
  for (size_t ln = 0; ln < lines.size(); ++ln) {
    std::string line = lines[ln];
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line = line.substr(0, hash);
    for (char& c : line)
      if (c == ',' || c == ';' || c == '[' || c == ']') c = ' ';
    for (const std::string& tok : SplitWhitespace(line)) {
      double v = 0;
      if (!ParseDouble(tok, &v))
        return ParseError(path.string(), static_cast<long>(ln + 1), "expected a number, found \"" + tok + "\"");
      values.push_back(v);
    }
  }
  if (values.size() != 16)
    return ParseError(path.string(), 0,
                      "expected 16 numbers (a 4x4 row-major transform matrix), found " + std::to_string(values.size()));
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = values[static_cast<size_t>(r * 4 + c)];
  const Status st = CheckSimilarity(m);
  if (!st.ok()) return InvalidArgument(path.string() + ": " + st.message());
  return m;
}

Sim3d SimilarityFromMatrix(const Eigen::Matrix4d& m) {
  const Eigen::Matrix3d a = m.topLeftCorner<3, 3>();
  const double s = std::cbrt(a.determinant());
  // The nearest rotation to a / s (polar decomposition through the SVD).
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(a / s, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d r = svd.matrixU() * svd.matrixV().transpose();
  return Sim3d(s, Eigen::Quaterniond(r), m.topRightCorner<3, 1>());
}

std::string FormatTransformFile(const Sim3d& transform, const std::string& comment) {
  std::string text;
  for (const std::string& line : SplitString(comment, '\n'))
    if (!line.empty()) text += "# " + line + "\n";
  const Eigen::Matrix4d m = transform.ToMatrix();
  char buf[64];
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      std::snprintf(buf, sizeof(buf), "%s%.17g", c > 0 ? " " : "", m(r, c));
      text += buf;
    }
    text += "\n";
  }
  return text;
}

Status WriteTransformFile(const std::filesystem::path& path, const Sim3d& transform, const std::string& comment) {
  return AtomicWriteString(path, FormatTransformFile(transform, comment));
}

}  // namespace semslam::io
