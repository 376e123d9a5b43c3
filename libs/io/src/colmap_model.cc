#include "semslam/io/colmap_model.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "number_format.h"
#include "semslam/core/file_util.h"

namespace semslam::io {
namespace fs = std::filesystem;
using internal::FormatDouble;

namespace {

struct ModelInfo {
  int id;
  const char* name;
  size_t num_params;
};

// COLMAP's camera model ids and parameter counts (src/colmap/sensor/models.h).
constexpr ModelInfo kModels[] = {
    {0, "SIMPLE_PINHOLE", 3},
    {1, "PINHOLE", 4},
    {2, "SIMPLE_RADIAL", 4},
    {3, "RADIAL", 5},
    {4, "OPENCV", 8},
    {5, "OPENCV_FISHEYE", 8},
    {6, "FULL_OPENCV", 12},
    {7, "FOV", 5},
    {8, "SIMPLE_RADIAL_FISHEYE", 4},
    {9, "RADIAL_FISHEYE", 5},
    {10, "THIN_PRISM_FISHEYE", 12},
};

const ModelInfo* ModelByName(const std::string& n) {
  for (const auto& m : kModels)
    if (n == m.name) return &m;
  return nullptr;
}
const ModelInfo* ModelById(int64_t id) {
  for (const auto& m : kModels)
    if (id == m.id) return &m;
  return nullptr;
}

Status CheckQuaternion(const std::string& file, long line, const Eigen::Quaterniond& q, Eigen::Quaterniond* out) {
  if (!q.coeffs().allFinite() || std::abs(q.norm() - 1.0) > 1e-3)
    return ParseError(file, line, "image quaternion (QW QX QY QZ) is not unit (norm " + std::to_string(q.norm()) + ")");
  *out = internal::NormalizeReadQuaternion(q);
  return Status::Ok();
}

// ---------------- text ----------------

// The lines of a text file one at a time, trimmed (images.txt needs raw pairs, so comments are
// skipped by the readers); the file is held once, never split into a vector of lines.
class TextLines {
 public:
  explicit TextLines(std::string text) : text_(std::move(text)), cursor_(text_) {}
  bool Next(std::string* line) {
    std::string_view l;
    if (!cursor_.Next(&l)) return false;
    *line = std::string(internal::TrimView(l));
    return true;
  }
  long line() const { return cursor_.line(); }

 private:
  std::string text_;
  internal::LineCursor cursor_;
};

bool IsSkippable(const std::string& l) { return l.empty() || l[0] == '#'; }

// Whitespace-separated fields of a line, at most `max_fields` of them (the count is exact).
std::vector<std::string> Fields(const std::string& line, size_t max_fields, size_t* count) {
  *count = internal::CountFields(line, false);
  return internal::FirstFields(line, false, max_fields);
}

// Camera models have at most 12 parameters (kModels); an unknown model up to this many.
constexpr size_t kMaxCameraParams = 64;

Status ReadCamerasText(const fs::path& p, ColmapModel* model) {
  SEMSLAM_ASSIGN_OR_RETURN(std::string text, ReadFileToString(p));
  TextLines t(std::move(text));
  const std::string file = p.string();
  for (std::string line; t.Next(&line);) {
    if (IsSkippable(line)) continue;
    const long ln = t.line();
    size_t n = 0;
    const auto tok = Fields(line, 4 + kMaxCameraParams, &n);
    if (n < 4) return ParseError(file, ln, "expected 'CAMERA_ID MODEL WIDTH HEIGHT PARAMS...'");
    if (n > 4 + kMaxCameraParams)
      return ParseError(file, ln,
                        "expected at most " + std::to_string(kMaxCameraParams) + " camera parameters, found " +
                            std::to_string(n - 4));
    ColmapCamera c;
    int64_t id = 0, w = 0, h = 0;
    if (!ParseInt64(tok[0], &id) || id < 0 || id > std::numeric_limits<uint32_t>::max())
      return ParseError(file, ln, "bad CAMERA_ID '" + tok[0] + "'");
    if (!ParseInt64(tok[2], &w) || !ParseInt64(tok[3], &h) || w <= 0 || h <= 0)
      return ParseError(file, ln, "bad WIDTH/HEIGHT");
    c.camera_id = static_cast<uint32_t>(id);
    c.model = tok[1];
    c.width = static_cast<uint64_t>(w);
    c.height = static_cast<uint64_t>(h);
    for (size_t k = 4; k < tok.size(); ++k) {
      double v;
      if (!ParseDouble(tok[k], &v))
        return ParseError(file, ln, "expected a finite camera parameter, found '" + tok[k] + "'");
      c.params.push_back(v);
    }
    if (const ModelInfo* m = ModelByName(c.model); m != nullptr && m->num_params != c.params.size())
      return ParseError(file, ln,
                        "model " + c.model + " needs " + std::to_string(m->num_params) + " parameters, found " +
                            std::to_string(c.params.size()));
    if (!model->cameras.emplace(c.camera_id, c).second) return ParseError(file, ln, "duplicated CAMERA_ID " + tok[0]);
  }
  return Status::Ok();
}

// POINTS2D line of an image: triples 'X Y POINT3D_ID', counted before anything is stored.
Status ReadPoints2dLine(const std::string& file, long ln, const std::string& line, ColmapImage* im) {
  const size_t n = internal::CountFields(line, false);
  if (n % 3 != 0)
    return ParseError(file, ln,
                      "expected POINTS2D as triples 'X Y POINT3D_ID', found " + std::to_string(n) + " values");
  im->points2d.reserve(n / 3);
  im->point3d_ids.reserve(n / 3);
  internal::FieldCursor fields(line, false);
  std::string_view f[3];
  for (size_t k = 0; fields.Next(&f[0]) && fields.Next(&f[1]) && fields.Next(&f[2]); ++k) {
    double x, y;
    int64_t pid;
    if (!ParseDouble(std::string(f[0]), &x) || !ParseDouble(std::string(f[1]), &y) ||
        !ParseInt64(std::string(f[2]), &pid))
      return ParseError(file, ln, "bad 2D point " + std::to_string(k));
    im->points2d.emplace_back(x, y);
    im->point3d_ids.push_back(pid);
  }
  return Status::Ok();
}

Status ReadImagesText(const fs::path& p, ColmapModel* model) {
  SEMSLAM_ASSIGN_OR_RETURN(std::string text, ReadFileToString(p));
  TextLines t(std::move(text));
  const std::string file = p.string();
  for (std::string line; t.Next(&line);) {
    if (IsSkippable(line)) continue;
    const long ln = t.line();
    size_t n = 0;
    const auto tok = Fields(line, 10, &n);
    if (n < 10)
      return ParseError(
          file, ln, "expected 'IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME', found " + std::to_string(n) + " fields");
    ColmapImage im;
    int64_t id = 0, cam = 0;
    if (!ParseInt64(tok[0], &id) || id < 0 || id > std::numeric_limits<uint32_t>::max())
      return ParseError(file, ln, "bad IMAGE_ID '" + tok[0] + "'");
    double v[7];
    for (int k = 0; k < 7; ++k)
      if (!ParseDouble(tok[static_cast<size_t>(k + 1)], &v[k]))
        return ParseError(file, ln, "expected a finite number, found '" + tok[static_cast<size_t>(k + 1)] + "'");
    if (!ParseInt64(tok[8], &cam) || cam < 0 || cam > std::numeric_limits<uint32_t>::max())
      return ParseError(file, ln, "bad CAMERA_ID '" + tok[8] + "'");
    im.image_id = static_cast<uint32_t>(id);
    im.camera_id = static_cast<uint32_t>(cam);
    SEMSLAM_RETURN_IF_ERROR(
        CheckQuaternion(file, ln, Eigen::Quaterniond(v[0], v[1], v[2], v[3]), &im.cam_from_world.rotation));
    im.cam_from_world.translation = Eigen::Vector3d(v[4], v[5], v[6]);
    // NAME may hold spaces: fields 10.. joined by one space.
    internal::FieldCursor rest(line, false);
    std::string_view f;
    for (size_t k = 0; rest.Next(&f); ++k)
      if (k >= 9) im.name += (k > 9 ? " " : "") + std::string(f);
    // The next line holds the 2D points (possibly empty).
    if (std::string pts_line; t.Next(&pts_line)) SEMSLAM_RETURN_IF_ERROR(ReadPoints2dLine(file, ln + 1, pts_line, &im));
    if (!model->images.emplace(im.image_id, im).second) return ParseError(file, ln, "duplicated IMAGE_ID " + tok[0]);
  }
  return Status::Ok();
}

// TRACK[] of a points3D.txt line: the `count` (IMAGE_ID, POINT2D_IDX) pairs after field 8.
Status ReadTrack(const std::string& file, long ln, const std::string& line, size_t count, ColmapPoint3D* pt) {
  internal::FieldCursor fields(line, false);
  std::string_view f;
  for (int k = 0; k < 8; ++k) (void)fields.Next(&f);
  pt->track.reserve(count);
  std::string_view a, b;
  for (size_t k = 0; fields.Next(&a) && fields.Next(&b); ++k) {
    int64_t im, idx;
    if (!ParseInt64(std::string(a), &im) || !ParseInt64(std::string(b), &idx) || im < 0 || idx < 0 ||
        im > std::numeric_limits<uint32_t>::max() || idx > std::numeric_limits<uint32_t>::max())
      return ParseError(file, ln, "bad track element " + std::to_string(k));
    pt->track.push_back({static_cast<uint32_t>(im), static_cast<uint32_t>(idx)});
  }
  return Status::Ok();
}

Status ReadPointsText(const fs::path& p, ColmapModel* model) {
  SEMSLAM_ASSIGN_OR_RETURN(std::string text, ReadFileToString(p));
  TextLines t(std::move(text));
  const std::string file = p.string();
  for (std::string line; t.Next(&line);) {
    if (IsSkippable(line)) continue;
    const long ln = t.line();
    size_t n = 0;
    const auto tok = Fields(line, 8, &n);
    if (n < 8 || (n - 8) % 2 != 0)
      return ParseError(
          file, ln,
          "expected 'POINT3D_ID X Y Z R G B ERROR (IMAGE_ID POINT2D_IDX)...', found " + std::to_string(n) + " fields");
    ColmapPoint3D pt;
    int64_t id;
    if (!ParseInt64(tok[0], &id) || id < 0) return ParseError(file, ln, "bad POINT3D_ID '" + tok[0] + "'");
    pt.point3d_id = static_cast<uint64_t>(id);
    for (int k = 0; k < 3; ++k)
      if (!ParseDouble(tok[static_cast<size_t>(k + 1)], &pt.xyz[k])) return ParseError(file, ln, "bad coordinate");
    for (int k = 0; k < 3; ++k) {
      int64_t c;
      if (!ParseInt64(tok[static_cast<size_t>(k + 4)], &c) || c < 0 || c > 255)
        return ParseError(file, ln, "colour must be integers in [0, 255]");
      pt.rgb[static_cast<size_t>(k)] = static_cast<uint8_t>(c);
    }
    if (!ParseDouble(tok[7], &pt.error)) return ParseError(file, ln, "bad ERROR '" + tok[7] + "'");
    SEMSLAM_RETURN_IF_ERROR(ReadTrack(file, ln, line, (n - 8) / 2, &pt));
    if (!model->points3d.emplace(pt.point3d_id, pt).second)
      return ParseError(file, ln, "duplicated POINT3D_ID " + tok[0]);
  }
  return Status::Ok();
}

// ---------------- binary ----------------

class Reader {
 public:
  Reader(const std::string& data, std::string file) : data_(data), file_(std::move(file)) {}
  template <typename T>
  Status Get(T* v, const char* what) {
    if (data_.size() - pos_ < sizeof(T))
      return ParseError(
          file_, 0,
          std::string("truncated file: data ends while reading ") + what + " (offset " + std::to_string(pos_) + ")");
    std::memcpy(v, data_.data() + pos_, sizeof(T));  // COLMAP binaries are little-endian, as is the host
    pos_ += sizeof(T);
    return Status::Ok();
  }
  Status GetString(std::string* s) {
    const size_t e = data_.find('\0', pos_);
    if (e == std::string::npos) return ParseError(file_, 0, "truncated file: image name is not terminated");
    *s = data_.substr(pos_, e - pos_);
    pos_ = e + 1;
    return Status::Ok();
  }
  // Counts are checked against the bytes left so a corrupt count cannot allocate absurdly.
  Status GetCount(uint64_t* n, size_t min_bytes_each, const char* what) {
    SEMSLAM_RETURN_IF_ERROR(Get(n, what));
    if (min_bytes_each > 0 && *n > (data_.size() - pos_) / min_bytes_each)
      return ParseError(file_, 0,
                        std::string("truncated or corrupt file: ") + what + " " + std::to_string(*n) +
                            " does not fit in the remaining " + std::to_string(data_.size() - pos_) + " bytes");
    return Status::Ok();
  }
  // A double that must be finite (text files reject NaN/inf the same way).
  Status GetFinite(double* v, const char* what) {
    SEMSLAM_RETURN_IF_ERROR(Get(v, what));
    if (!std::isfinite(*v))
      return ParseError(file_, 0,
                        std::string(what) + " is not finite (offset " + std::to_string(pos_ - sizeof(double)) + ")");
    return Status::Ok();
  }
  bool AtEnd() const { return pos_ == data_.size(); }
  const std::string& file() const { return file_; }

 private:
  const std::string& data_;
  std::string file_;
  size_t pos_ = 0;
};

Status ExpectEnd(const Reader& r) {
  if (!r.AtEnd()) return ParseError(r.file(), 0, "unexpected bytes after the last record");
  return Status::Ok();
}

Status ReadCamerasBinary(const fs::path& p, ColmapModel* model) {
  SEMSLAM_ASSIGN_OR_RETURN(std::string data, ReadFileToString(p));
  Reader r(data, p.string());
  uint64_t n;
  SEMSLAM_RETURN_IF_ERROR(r.GetCount(&n, 24, "number of cameras"));
  for (uint64_t i = 0; i < n; ++i) {
    ColmapCamera c;
    int32_t model_id;
    SEMSLAM_RETURN_IF_ERROR(r.Get(&c.camera_id, "camera id"));
    SEMSLAM_RETURN_IF_ERROR(r.Get(&model_id, "camera model id"));
    SEMSLAM_RETURN_IF_ERROR(r.Get(&c.width, "width"));
    SEMSLAM_RETURN_IF_ERROR(r.Get(&c.height, "height"));
    const ModelInfo* m = ModelById(model_id);
    if (m == nullptr)
      return ParseError(r.file(), 0,
                        "camera " + std::to_string(c.camera_id) + ": unknown camera model id " +
                            std::to_string(model_id) + " (expected 0 to 10)");
    if (c.width == 0 || c.height == 0)
      return ParseError(r.file(), 0, "camera " + std::to_string(c.camera_id) + ": width and height must be > 0");
    c.model = m->name;
    c.params.resize(m->num_params);
    for (auto& v : c.params) SEMSLAM_RETURN_IF_ERROR(r.GetFinite(&v, "camera parameter"));
    if (!model->cameras.emplace(c.camera_id, c).second)
      return ParseError(r.file(), 0, "duplicated camera id " + std::to_string(c.camera_id));
  }
  return ExpectEnd(r);
}

Status ReadImagesBinary(const fs::path& p, ColmapModel* model) {
  SEMSLAM_ASSIGN_OR_RETURN(std::string data, ReadFileToString(p));
  Reader r(data, p.string());
  uint64_t n;
  SEMSLAM_RETURN_IF_ERROR(r.GetCount(&n, 73, "number of images"));
  for (uint64_t i = 0; i < n; ++i) {
    ColmapImage im;
    double q[4], t[3];
    SEMSLAM_RETURN_IF_ERROR(r.Get(&im.image_id, "image id"));
    for (double& v : q) SEMSLAM_RETURN_IF_ERROR(r.Get(&v, "qvec"));
    for (double& v : t) SEMSLAM_RETURN_IF_ERROR(r.GetFinite(&v, "tvec"));
    SEMSLAM_RETURN_IF_ERROR(r.Get(&im.camera_id, "camera id"));
    SEMSLAM_RETURN_IF_ERROR(r.GetString(&im.name));
    SEMSLAM_RETURN_IF_ERROR(
        CheckQuaternion(r.file(), 0, Eigen::Quaterniond(q[0], q[1], q[2], q[3]), &im.cam_from_world.rotation));
    im.cam_from_world.translation = Eigen::Vector3d(t[0], t[1], t[2]);
    uint64_t np;
    SEMSLAM_RETURN_IF_ERROR(r.GetCount(&np, 24, "number of 2D points"));
    im.points2d.resize(np);
    im.point3d_ids.resize(np);
    for (uint64_t k = 0; k < np; ++k) {
      SEMSLAM_RETURN_IF_ERROR(r.GetFinite(&im.points2d[k].x(), "2D point"));
      SEMSLAM_RETURN_IF_ERROR(r.GetFinite(&im.points2d[k].y(), "2D point"));
      SEMSLAM_RETURN_IF_ERROR(r.Get(&im.point3d_ids[k], "3D point id"));
    }
    if (!model->images.emplace(im.image_id, im).second)
      return ParseError(r.file(), 0, "duplicated image id " + std::to_string(im.image_id));
  }
  return ExpectEnd(r);
}

Status ReadPointsBinary(const fs::path& p, ColmapModel* model) {
  SEMSLAM_ASSIGN_OR_RETURN(std::string data, ReadFileToString(p));
  Reader r(data, p.string());
  uint64_t n;
  SEMSLAM_RETURN_IF_ERROR(r.GetCount(&n, 51, "number of 3D points"));
  for (uint64_t i = 0; i < n; ++i) {
    ColmapPoint3D pt;
    SEMSLAM_RETURN_IF_ERROR(r.Get(&pt.point3d_id, "point id"));
    for (int k = 0; k < 3; ++k) SEMSLAM_RETURN_IF_ERROR(r.GetFinite(&pt.xyz[k], "xyz"));
    for (auto& c : pt.rgb) SEMSLAM_RETURN_IF_ERROR(r.Get(&c, "rgb"));
    SEMSLAM_RETURN_IF_ERROR(r.GetFinite(&pt.error, "error"));
    uint64_t len;
    SEMSLAM_RETURN_IF_ERROR(r.GetCount(&len, 8, "track length"));
    pt.track.resize(len);
    for (auto& e : pt.track) {
      SEMSLAM_RETURN_IF_ERROR(r.Get(&e.image_id, "track image id"));
      SEMSLAM_RETURN_IF_ERROR(r.Get(&e.point2d_idx, "track point index"));
    }
    if (!model->points3d.emplace(pt.point3d_id, pt).second)
      return ParseError(r.file(), 0, "duplicated point id " + std::to_string(pt.point3d_id));
  }
  return ExpectEnd(r);
}

template <typename T>
void Put(std::string* out, const T& v) {
  out->append(reinterpret_cast<const char*>(&v), sizeof(T));
}

}  // namespace

Expected<ColmapModel> ReadColmapModel(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return NotFound(dir.string() + ": COLMAP model folder does not exist");
  ColmapModel model;
  const bool bin =
      fs::exists(dir / "cameras.bin", ec) && fs::exists(dir / "images.bin", ec) && fs::exists(dir / "points3D.bin", ec);
  const bool txt =
      fs::exists(dir / "cameras.txt", ec) && fs::exists(dir / "images.txt", ec) && fs::exists(dir / "points3D.txt", ec);
  if (bin) {
    SEMSLAM_RETURN_IF_ERROR(ReadCamerasBinary(dir / "cameras.bin", &model));
    SEMSLAM_RETURN_IF_ERROR(ReadImagesBinary(dir / "images.bin", &model));
    SEMSLAM_RETURN_IF_ERROR(ReadPointsBinary(dir / "points3D.bin", &model));
  } else if (txt) {
    SEMSLAM_RETURN_IF_ERROR(ReadCamerasText(dir / "cameras.txt", &model));
    SEMSLAM_RETURN_IF_ERROR(ReadImagesText(dir / "images.txt", &model));
    SEMSLAM_RETURN_IF_ERROR(ReadPointsText(dir / "points3D.txt", &model));
  } else {
    return NotFound(dir.string() + ": expected cameras, images and points3D as .bin or .txt");
  }
  // Cross references.
  for (const auto& [id, im] : model.images)
    if (!model.cameras.count(im.camera_id))
      return FailedPrecondition(dir.string() + ": image " + std::to_string(id) + " refers to missing camera " +
                                std::to_string(im.camera_id));
  return model;
}

Status WriteColmapModel(const fs::path& dir, const ColmapModel& model, bool binary) {
  for (const auto& [id, c] : model.cameras) {
    const ModelInfo* m = ModelByName(c.model);
    if (m == nullptr && binary)
      return InvalidArgument("cannot write " + dir.string() + ": unknown COLMAP camera model '" + c.model + "'");
    if (m != nullptr && m->num_params != c.params.size())
      return InvalidArgument("cannot write " + dir.string() + ": camera " + std::to_string(id) + " (" + c.model +
                             ") needs " + std::to_string(m->num_params) + " parameters");
  }
  for (const auto& [id, im] : model.images) {
    if (im.points2d.size() != im.point3d_ids.size())
      return InvalidArgument("cannot write " + dir.string() + ": image " + std::to_string(id) +
                             " has different numbers of 2D points and 3D ids");
    if (binary && im.name.find('\0') != std::string::npos)
      return InvalidArgument("cannot write " + dir.string() + ": image name contains a NUL byte");
    if (!binary && im.name.find_first_of("\n\r") != std::string::npos)
      return InvalidArgument("cannot write " + dir.string() + ": image name contains a newline");
  }
  SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(dir));
  std::string cams, imgs, pts;
  if (binary) {
    Put<uint64_t>(&cams, model.cameras.size());
    for (const auto& [id, c] : model.cameras) {
      Put<uint32_t>(&cams, c.camera_id);
      Put<int32_t>(&cams, ModelByName(c.model)->id);
      Put<uint64_t>(&cams, c.width);
      Put<uint64_t>(&cams, c.height);
      for (double v : c.params) Put<double>(&cams, v);
    }
    Put<uint64_t>(&imgs, model.images.size());
    for (const auto& [id, im] : model.images) {
      Put<uint32_t>(&imgs, im.image_id);
      const auto& q = im.cam_from_world.rotation;
      for (double v : {q.w(), q.x(), q.y(), q.z()}) Put<double>(&imgs, v);
      for (int k = 0; k < 3; ++k) Put<double>(&imgs, im.cam_from_world.translation[k]);
      Put<uint32_t>(&imgs, im.camera_id);
      imgs += im.name;
      imgs.push_back('\0');
      Put<uint64_t>(&imgs, im.points2d.size());
      for (size_t k = 0; k < im.points2d.size(); ++k) {
        Put<double>(&imgs, im.points2d[k].x());
        Put<double>(&imgs, im.points2d[k].y());
        Put<int64_t>(&imgs, im.point3d_ids[k]);
      }
    }
    Put<uint64_t>(&pts, model.points3d.size());
    for (const auto& [id, p] : model.points3d) {
      Put<uint64_t>(&pts, p.point3d_id);
      for (int k = 0; k < 3; ++k) Put<double>(&pts, p.xyz[k]);
      for (uint8_t c : p.rgb) Put<uint8_t>(&pts, c);
      Put<double>(&pts, p.error);
      Put<uint64_t>(&pts, p.track.size());
      for (const auto& e : p.track) {
        Put<uint32_t>(&pts, e.image_id);
        Put<uint32_t>(&pts, e.point2d_idx);
      }
    }
  } else {
    std::ostringstream c;
    c << "# Camera list with one line of data per camera:\n#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
      << "# Number of cameras: " << model.cameras.size() << "\n";
    for (const auto& [id, cam] : model.cameras) {
      c << cam.camera_id << " " << cam.model << " " << cam.width << " " << cam.height;
      for (double v : cam.params) c << " " << FormatDouble(v);
      c << "\n";
    }
    cams = c.str();
    std::ostringstream o;
    size_t total = 0;
    for (const auto& [id, im] : model.images) total += im.points2d.size();
    o << "# Image list with two lines of data per image:\n"
      << "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
      << "# Number of images: " << model.images.size() << ", mean observations per image: "
      << (model.images.empty() ? 0.0 : static_cast<double>(total) / model.images.size()) << "\n";
    for (const auto& [id, im] : model.images) {
      const auto& q = im.cam_from_world.rotation;
      const auto& t = im.cam_from_world.translation;
      o << im.image_id;
      for (double v : {q.w(), q.x(), q.y(), q.z(), t.x(), t.y(), t.z()}) o << " " << FormatDouble(v);
      o << " " << im.camera_id << " " << im.name << "\n";
      for (size_t k = 0; k < im.points2d.size(); ++k)
        o << (k ? " " : "") << FormatDouble(im.points2d[k].x()) << " " << FormatDouble(im.points2d[k].y()) << " "
          << im.point3d_ids[k];
      o << "\n";
    }
    imgs = o.str();
    std::ostringstream p;
    double mean_track = 0;
    for (const auto& [id, pt] : model.points3d) mean_track += static_cast<double>(pt.track.size());
    p << "# 3D point list with one line of data per point:\n"
      << "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
      << "# Number of points: " << model.points3d.size()
      << ", mean track length: " << (model.points3d.empty() ? 0.0 : mean_track / model.points3d.size()) << "\n";
    for (const auto& [id, pt] : model.points3d) {
      p << pt.point3d_id << " " << FormatDouble(pt.xyz.x()) << " " << FormatDouble(pt.xyz.y()) << " "
        << FormatDouble(pt.xyz.z()) << " " << int(pt.rgb[0]) << " " << int(pt.rgb[1]) << " " << int(pt.rgb[2]) << " "
        << FormatDouble(pt.error);
      for (const auto& e : pt.track) p << " " << e.image_id << " " << e.point2d_idx;
      p << "\n";
    }
    pts = p.str();
  }
  const std::string ext = binary ? ".bin" : ".txt";
  SEMSLAM_RETURN_IF_ERROR(AtomicWriteString(dir / ("cameras" + ext), cams));
  SEMSLAM_RETURN_IF_ERROR(AtomicWriteString(dir / ("images" + ext), imgs));
  return AtomicWriteString(dir / ("points3D" + ext), pts);
}

Expected<Camera> PinholeFromColmapCamera(const ColmapCamera& c, const std::string& where) {
  const std::string what = where + ": camera " + std::to_string(c.camera_id) + " (" + c.model + ")";
  const auto w = static_cast<int>(c.width), h = static_cast<int>(c.height);
  if (c.width > 1000000 || c.height > 1000000) return InvalidArgument(what + ": image size out of range");
  Camera cam;
  if (c.model == "PINHOLE" && c.params.size() == 4) {
    cam = Camera::Pinhole(w, h, c.params[0], c.params[1], c.params[2] - 0.5, c.params[3] - 0.5);
  } else if (c.model == "SIMPLE_PINHOLE" && c.params.size() == 3) {
    cam = Camera::Pinhole(w, h, c.params[0], c.params[0], c.params[1] - 0.5, c.params[2] - 0.5);
  } else {
    return InvalidArgument(what + ": only PINHOLE and SIMPLE_PINHOLE cameras are read; run `colmap "
                           "image_undistorter --output_type COLMAP` on the model first");
  }
  if (Status s = cam.Check(); !s.ok()) return InvalidArgument(what + ": " + s.message());
  return cam;
}

ColmapCamera ColmapCameraFromPinhole(const Camera& camera, uint32_t camera_id) {
  ColmapCamera c;
  c.camera_id = camera_id;
  c.model = "PINHOLE";
  c.width = static_cast<uint64_t>(camera.width);
  c.height = static_cast<uint64_t>(camera.height);
  c.params = {camera.fx, camera.fy, camera.cx + 0.5, camera.cy + 0.5};
  return c;
}

Expected<Image<float>> ReadColmapDenseArray(const std::filesystem::path& path) {
  SEMSLAM_ASSIGN_OR_RETURN(const std::string data, ReadFileToString(path));
  int64_t dims[3] = {0, 0, 0};
  size_t pos = 0;
  for (int64_t& d : dims) {
    const size_t amp = data.find('&', pos);
    if (amp == std::string::npos || amp == pos || amp - pos > 9 || !ParseInt64(data.substr(pos, amp - pos), &d) ||
        d < 1)
      return InvalidArgument(path.string() + ": expected a COLMAP array header \"width&height&channels&\"");
    pos = amp + 1;
  }
  const auto count = static_cast<uint64_t>(dims[0]) * static_cast<uint64_t>(dims[1]) * static_cast<uint64_t>(dims[2]);
  if (dims[2] > 64 || count * sizeof(float) != data.size() - pos)
    return InvalidArgument(path.string() + ": COLMAP array header " + std::to_string(dims[0]) + "x" +
                           std::to_string(dims[1]) + "x" + std::to_string(dims[2]) + " does not match the " +
                           std::to_string(data.size() - pos) + " data bytes");
  const int w = static_cast<int>(dims[0]), h = static_cast<int>(dims[1]), c = static_cast<int>(dims[2]);
  Image<float> image(w, h, c, 0.0f);
  const size_t plane = static_cast<size_t>(w) * static_cast<size_t>(h);
  for (int ch = 0; ch < c; ++ch)
    for (size_t i = 0; i < plane; ++i) {
      uint32_t bits = 0;
      const auto* b = reinterpret_cast<const unsigned char*>(data.data() + pos + (ch * plane + i) * 4);
      bits = static_cast<uint32_t>(b[0]) | static_cast<uint32_t>(b[1]) << 8 | static_cast<uint32_t>(b[2]) << 16 |
             static_cast<uint32_t>(b[3]) << 24;
      float v = 0;
      std::memcpy(&v, &bits, 4);
      image.data()[i * static_cast<size_t>(c) + static_cast<size_t>(ch)] = v;
    }
  return image;
}

Status WriteColmapDenseArray(const std::filesystem::path& path, const Image<float>& image) {
  if (image.empty()) return InvalidArgument(path.string() + ": empty image for a COLMAP array");
  std::string out = std::to_string(image.width()) + "&" + std::to_string(image.height()) + "&" +
                    std::to_string(image.channels()) + "&";
  const size_t plane = image.num_pixels(), c = static_cast<size_t>(image.channels());
  const size_t header = out.size();
  out.resize(header + plane * c * 4);
  for (size_t ch = 0; ch < c; ++ch)
    for (size_t i = 0; i < plane; ++i) {
      uint32_t bits = 0;
      std::memcpy(&bits, &image.data()[i * c + ch], 4);
      char* b = &out[header + (ch * plane + i) * 4];
      for (int k = 0; k < 4; ++k) b[k] = static_cast<char>((bits >> (8 * k)) & 0xFF);
    }
  return AtomicWriteString(path, out);
}

}  // namespace semslam::io
