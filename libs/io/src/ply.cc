#include "semslam/io/ply.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "number_format.h"
#include "semslam/core/file_util.h"

namespace semslam::io {
namespace fs = std::filesystem;

namespace {

enum class Type { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

bool ParseType(const std::string& s, Type* t) {
  if (s == "char" || s == "int8")
    *t = Type::kInt8;
  else if (s == "uchar" || s == "uint8")
    *t = Type::kUint8;
  else if (s == "short" || s == "int16")
    *t = Type::kInt16;
  else if (s == "ushort" || s == "uint16")
    *t = Type::kUint16;
  else if (s == "int" || s == "int32")
    *t = Type::kInt32;
  else if (s == "uint" || s == "uint32")
    *t = Type::kUint32;
  else if (s == "float" || s == "float32")
    *t = Type::kFloat32;
  else if (s == "double" || s == "float64")
    *t = Type::kFloat64;
  else
    return false;
  return true;
}

size_t TypeSize(Type t) {
  switch (t) {
    case Type::kInt8:
    case Type::kUint8:
      return 1;
    case Type::kInt16:
    case Type::kUint16:
      return 2;
    case Type::kInt32:
    case Type::kUint32:
    case Type::kFloat32:
      return 4;
    case Type::kFloat64:
      return 8;
  }
  return 0;
}

bool IsFloatType(Type t) { return t == Type::kFloat32 || t == Type::kFloat64; }

// What a property feeds in the mesh.
enum class Target {
  kSkip,
  kX,
  kY,
  kZ,
  kNx,
  kNy,
  kNz,
  kRed,
  kGreen,
  kBlue,
  kLabel,
  kInstance,
  kConfidence,
  kFaceIndices,
  kFaceLabel
};

struct Property {
  std::string name;
  Type type = Type::kFloat32;
  bool is_list = false;
  Type count_type = Type::kUint8;
  Target target = Target::kSkip;
};

struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> properties;
  long header_line = 0;
};

enum class Format { kAscii, kBinaryLittle, kBinaryBig };

// Hard limit on the records of one element (ply.h), checked before anything is allocated.
constexpr uint64_t kMaxPlyElementCount = (uint64_t{1} << 31) - 1;

Target VertexTarget(const std::string& n) {
  if (n == "x") return Target::kX;
  if (n == "y") return Target::kY;
  if (n == "z") return Target::kZ;
  if (n == "nx" || n == "normal_x") return Target::kNx;
  if (n == "ny" || n == "normal_y") return Target::kNy;
  if (n == "nz" || n == "normal_z") return Target::kNz;
  if (n == "red" || n == "diffuse_red" || n == "r") return Target::kRed;
  if (n == "green" || n == "diffuse_green" || n == "g") return Target::kGreen;
  if (n == "blue" || n == "diffuse_blue" || n == "b") return Target::kBlue;
  if (n == "label" || n == "class" || n == "semantic" || n == "class_id") return Target::kLabel;
  if (n == "instance" || n == "instance_id" || n == "objectId") return Target::kInstance;
  if (n == "confidence" || n == "quality" || n == "scalar_confidence") return Target::kConfidence;
  return Target::kSkip;
}

bool HostIsLittleEndian() {
  const uint16_t one = 1;
  unsigned char b;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

inline double DecodeScalar(const unsigned char* p, Type t, bool swap);

// Reads binary scalars with bounds checks.
class BinaryCursor {
 public:
  BinaryCursor(const std::string& data, size_t pos, bool big_endian)
      : data_(data), pos_(pos), swap_(big_endian == HostIsLittleEndian()) {}
  bool Read(Type t, double* out) {
    const size_t n = TypeSize(t);
    if (data_.size() - pos_ < n) return false;
    *out = DecodeScalar(reinterpret_cast<const unsigned char*>(data_.data()) + pos_, t, swap_);
    pos_ += n;
    return true;
  }
  bool Skip(size_t n) {
    if (data_.size() - pos_ < n) return false;
    pos_ += n;
    return true;
  }
  size_t remaining() const { return data_.size() - pos_; }
  const unsigned char* here() const { return reinterpret_cast<const unsigned char*>(data_.data()) + pos_; }
  bool swap() const { return swap_; }

 private:
  const std::string& data_;
  size_t pos_;
  bool swap_;
};

// One scalar from raw bytes (bounds already checked).
inline double DecodeScalar(const unsigned char* p, Type t, bool swap) {
  unsigned char b[8];
  const size_t n = TypeSize(t);
  std::memcpy(b, p, n);
  if (swap) std::reverse(b, b + n);
  switch (t) {
    case Type::kInt8: {
      int8_t v;
      std::memcpy(&v, b, 1);
      return v;
    }
    case Type::kUint8:
      return b[0];
    case Type::kInt16: {
      int16_t v;
      std::memcpy(&v, b, 2);
      return v;
    }
    case Type::kUint16: {
      uint16_t v;
      std::memcpy(&v, b, 2);
      return v;
    }
    case Type::kInt32: {
      int32_t v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case Type::kUint32: {
      uint32_t v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case Type::kFloat32: {
      float v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case Type::kFloat64: {
      double v;
      std::memcpy(&v, b, 8);
      return v;
    }
  }
  return 0;
}

// Reads ASCII tokens; one element instance per line.
class AsciiCursor {
 public:
  AsciiCursor(const std::string& data, size_t pos, long line) : data_(data), pos_(pos), line_(line) {}
  // Moves to the next non-empty line; false at end of file.
  bool NextLine() {
    while (pos_ < data_.size()) {
      const size_t e = data_.find('\n', pos_);
      const size_t end = e == std::string::npos ? data_.size() : e;
      ++line_;
      std::string_view l(data_.data() + pos_, end - pos_);
      pos_ = e == std::string::npos ? data_.size() : e + 1;
      const auto b = l.find_first_not_of(" \t\r");
      if (b == std::string_view::npos) continue;
      cur_ = l.substr(b);
      return true;
    }
    return false;
  }
  bool Read(double* out, std::string* token) {
    token->clear();
    size_t b = 0;
    while (b < cur_.size() && (cur_[b] == ' ' || cur_[b] == '\t' || cur_[b] == '\r')) ++b;
    if (b == cur_.size()) return false;
    size_t e = b;
    while (e < cur_.size() && cur_[e] != ' ' && cur_[e] != '\t' && cur_[e] != '\r') ++e;
    *token = std::string(cur_.substr(b, e - b));
    cur_ = cur_.substr(e);
    return ParseDouble(*token, out, /*allow_non_finite=*/true);
  }
  bool AtLineEnd() const { return cur_.find_first_not_of(" \t\r") == std::string_view::npos; }
  size_t remaining() const { return data_.size() - pos_; }
  long line() const { return line_; }

 private:
  const std::string& data_;
  size_t pos_;
  long line_;
  std::string_view cur_;
};

Status HeaderError(const fs::path& path, long line, const std::string& what) {
  return ParseError(path.string(), line, "PLY header: " + what);
}

uint8_t ToColor(double v, Type t) {
  if (IsFloatType(t)) v = v <= 1.0 ? v * 255.0 : v;  // float colours in [0, 1]
  if (t == Type::kUint16) v /= 257.0;
  if (!(v > 0)) return 0;
  if (v >= 255) return 255;
  return static_cast<uint8_t>(std::lround(v));
}

// Stores one vertex property value; false when it is out of range for its attribute.
bool AssignVertex(Mesh* mesh, size_t i, const Property& p, double v) {
  switch (p.target) {
    case Target::kX:
    case Target::kY:
    case Target::kZ: {
      // Finite as a float: NaN, infinities and doubles beyond the float range are errors.
      const float f = static_cast<float>(v);
      if (!std::isfinite(f)) return false;
      mesh->vertices[i][static_cast<int>(p.target) - static_cast<int>(Target::kX)] = f;
      break;
    }
    case Target::kNx:
      mesh->normals[i].x() = static_cast<float>(v);
      break;
    case Target::kNy:
      mesh->normals[i].y() = static_cast<float>(v);
      break;
    case Target::kNz:
      mesh->normals[i].z() = static_cast<float>(v);
      break;
    case Target::kRed:
      mesh->colors[i][0] = ToColor(v, p.type);
      break;
    case Target::kGreen:
      mesh->colors[i][1] = ToColor(v, p.type);
      break;
    case Target::kBlue:
      mesh->colors[i][2] = ToColor(v, p.type);
      break;
    case Target::kLabel:
      if (!(v >= 0 && v <= 65535) || v != std::floor(v)) return false;
      mesh->labels[i] = static_cast<uint16_t>(v);
      break;
    case Target::kInstance:
      if (!(v >= 0 && v <= 4294967295.0) || v != std::floor(v)) return false;
      mesh->instances[i] = static_cast<uint32_t>(v);
      break;
    case Target::kConfidence:
      mesh->confidences[i] = static_cast<float>(v);
      break;
    default:
      break;
  }
  return true;
}

// ---- header ----

struct PlyHeader {
  Format format = Format::kAscii;
  std::vector<Element> elements;
  size_t body_pos = 0;  // offset of the first body byte
  long body_line = 0;   // number of the last header line
};

// Reads the header line by line ('\n' or "\r\n" endings).
class HeaderLines {
 public:
  explicit HeaderLines(const std::string& data) : data_(data) {}
  bool Next(std::string* out) {
    if (pos_ >= data_.size()) return false;
    const size_t e = data_.find('\n', pos_);
    if (e == std::string::npos) {
      *out = data_.substr(pos_);
      pos_ = data_.size();
    } else {
      *out = data_.substr(pos_, e - pos_);
      pos_ = e + 1;
    }
    if (!out->empty() && out->back() == '\r') out->pop_back();
    ++line_;
    return true;
  }
  size_t pos() const { return pos_; }
  long line() const { return line_; }

 private:
  const std::string& data_;
  size_t pos_ = 0;
  long line_ = 0;
};

Status ParseFormatLine(const std::vector<std::string>& tok, const fs::path& path, long line, Format* format) {
  if (tok.size() < 2)
    return HeaderError(path, line, "expected 'format <ascii|binary_little_endian|binary_big_endian> 1.0'");
  if (tok[1] == "ascii")
    *format = Format::kAscii;
  else if (tok[1] == "binary_little_endian")
    *format = Format::kBinaryLittle;
  else if (tok[1] == "binary_big_endian")
    *format = Format::kBinaryBig;
  else
    return HeaderError(path, line, "unknown format '" + tok[1] + "'");
  return Status::Ok();
}

Status ParseElementLine(const std::vector<std::string>& tok, const fs::path& path, long line,
                        std::vector<Element>* elements) {
  int64_t count = 0;
  if (tok.size() != 3 || !ParseInt64(tok[2], &count) || count < 0)
    return HeaderError(path, line, "expected 'element <name> <count>' with a count in [0, 2^63)");
  if (static_cast<uint64_t>(count) > kMaxPlyElementCount)
    return HeaderError(path, line,
                       "element '" + tok[1] + "' declares " + tok[2] + " records, more than the limit of " +
                           std::to_string(kMaxPlyElementCount));
  Element e;
  e.name = tok[1];
  e.count = static_cast<uint64_t>(count);
  e.header_line = line;
  elements->push_back(e);
  return Status::Ok();
}

// A property line of element e; sets what the property feeds in the mesh.
Status ParsePropertyLine(const std::vector<std::string>& tok, const fs::path& path, long line, Element* e) {
  Property p;
  if (tok.size() == 5 && tok[1] == "list") {
    p.is_list = true;
    if (!ParseType(tok[2], &p.count_type) || !ParseType(tok[3], &p.type) || IsFloatType(p.count_type))
      return HeaderError(path, line, "bad list types '" + tok[2] + " " + tok[3] + "'");
    p.name = tok[4];
  } else if (tok.size() == 3) {
    if (!ParseType(tok[1], &p.type)) return HeaderError(path, line, "unknown property type '" + tok[1] + "'");
    p.name = tok[2];
  } else {
    return HeaderError(path, line, "expected 'property <type> <name>' or 'property list <count type> <type> <name>'");
  }
  if (e->name == "vertex" && !p.is_list) p.target = VertexTarget(p.name);
  if (e->name == "face" && p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index")) {
    if (IsFloatType(p.type)) return HeaderError(path, line, "face indices must be integers");
    p.target = Target::kFaceIndices;
  }
  if (e->name == "face" && !p.is_list && (p.name == "label" || p.name == "class")) p.target = Target::kFaceLabel;
  e->properties.push_back(p);
  return Status::Ok();
}

Expected<PlyHeader> ParseHeader(const std::string& data, const fs::path& path) {
  HeaderLines lines(data);
  std::string line;
  if (!lines.Next(&line) || Trim(line) != "ply")
    return ParseError(path.string(), 1, "not a PLY file (expected 'ply' on the first line)");
  PlyHeader h;
  bool have_format = false, have_end = false;
  while (lines.Next(&line)) {
    const auto tok = SplitWhitespace(line);
    if (tok.empty()) continue;
    if (tok[0] == "comment" || tok[0] == "obj_info") continue;
    if (tok[0] == "end_header") {
      have_end = true;
      break;
    }
    if (tok[0] == "format") {
      SEMSLAM_RETURN_IF_ERROR(ParseFormatLine(tok, path, lines.line(), &h.format));
      have_format = true;
    } else if (tok[0] == "element") {
      SEMSLAM_RETURN_IF_ERROR(ParseElementLine(tok, path, lines.line(), &h.elements));
    } else if (tok[0] == "property") {
      if (h.elements.empty()) return HeaderError(path, lines.line(), "property before any element");
      SEMSLAM_RETURN_IF_ERROR(ParsePropertyLine(tok, path, lines.line(), &h.elements.back()));
    } else {
      return HeaderError(path, lines.line(), "unexpected keyword '" + tok[0] + "'");
    }
  }
  if (!have_format) return HeaderError(path, lines.line(), "missing 'format' line");
  if (!have_end) return HeaderError(path, lines.line(), "missing 'end_header' (file truncated?)");
  h.body_pos = lines.pos();
  h.body_line = lines.line();
  return h;
}

// Smallest size one record of `e` can have: binary, its scalars plus the count of each list
// (an empty list); ASCII, one character and one separator per value (a list at least its count).
uint64_t MinRecordBytes(const Element& e, bool ascii) {
  if (ascii) return 2 * static_cast<uint64_t>(std::max<size_t>(e.properties.size(), 1));
  uint64_t n = 0;
  for (const auto& p : e.properties) n += TypeSize(p.is_list ? p.count_type : p.type);
  return n;
}

// Every count in the header against the bytes after it, before anything is allocated: a corrupt
// or hostile count ("element face 1000000000000" in a 217-byte file) is an error, not a
// std::bad_alloc. An ASCII file may lack the last newline, hence one byte of slack.
Status CheckElementSizes(const PlyHeader& h, size_t data_size, const fs::path& path) {
  const bool ascii = h.format == Format::kAscii;
  const uint64_t body = data_size - h.body_pos;
  uint64_t budget = body + (ascii ? 1 : 0);
  for (const auto& e : h.elements) {
    const uint64_t min_bytes = MinRecordBytes(e, ascii);
    if (min_bytes == 0) continue;  // a binary element without properties occupies no bytes
    if (e.count > budget / min_bytes)
      return ParseError(path.string(), e.header_line,
                        "truncated PLY: element '" + e.name + "' declares " + std::to_string(e.count) +
                            " records of at least " + std::to_string(min_bytes) + " bytes each, but only " +
                            std::to_string(body) + " bytes follow the header (for all elements)");
    budget -= e.count * min_bytes;
  }
  return Status::Ok();
}

// ---- body ----

// The element the mesh's vertices come from: the last one named "vertex" (nullptr if none).
const Element* VertexElement(const PlyHeader& h) {
  const Element* vertex_el = nullptr;
  for (const auto& e : h.elements)
    if (e.name == "vertex") vertex_el = &e;
  return vertex_el;
}

bool FacesHaveLabels(const PlyHeader& h) {
  bool face_has_label = false;
  for (const auto& e : h.elements)
    if (e.name == "face")
      for (const auto& p : e.properties) face_has_label |= p.target == Target::kFaceLabel;
  return face_has_label;
}

// Sizes the mesh's vertex attributes for the properties the vertex element has.
Status AllocateVertices(const PlyHeader& h, const Element& vertex_el, const fs::path& path, size_t data_size,
                        Mesh* mesh) {
  bool has_xyz[3] = {false, false, false};
  bool has_n = false, has_c = false, has_l = false, has_i = false, has_conf = false;
  for (const auto& p : vertex_el.properties) {
    switch (p.target) {
      case Target::kX:
        has_xyz[0] = true;
        break;
      case Target::kY:
        has_xyz[1] = true;
        break;
      case Target::kZ:
        has_xyz[2] = true;
        break;
      case Target::kNx:
      case Target::kNy:
      case Target::kNz:
        has_n = true;
        break;
      case Target::kRed:
      case Target::kGreen:
      case Target::kBlue:
        has_c = true;
        break;
      case Target::kLabel:
        has_l = true;
        break;
      case Target::kInstance:
        has_i = true;
        break;
      case Target::kConfidence:
        has_conf = true;
        break;
      default:
        break;
    }
  }
  if (!(has_xyz[0] && has_xyz[1] && has_xyz[2]))
    return HeaderError(path, vertex_el.header_line, "vertex element lacks x, y or z");
  if (vertex_el.count > std::numeric_limits<uint32_t>::max())
    return HeaderError(path, vertex_el.header_line, "too many vertices");
  // Guard against absurd counts before reserving (each vertex needs at least 3 bytes).
  const size_t n = static_cast<size_t>(vertex_el.count);
  if (h.format != Format::kAscii && n > data_size)
    return ParseError(path.string(), 0,
                      "truncated PLY: header declares " + std::to_string(n) + " vertices but the file has " +
                          std::to_string(data_size - h.body_pos) + " data bytes");
  mesh->vertices.assign(n, Eigen::Vector3f::Zero());
  if (has_n) mesh->normals.assign(n, Eigen::Vector3f::Zero());
  if (has_c) mesh->colors.assign(n, {0, 0, 0});
  if (has_l) mesh->labels.assign(n, 0);
  if (has_i) mesh->instances.assign(n, 0);
  if (has_conf) mesh->confidences.assign(n, 0.f);
  return Status::Ok();
}

// True when every property is a scalar; *stride is the record size in bytes.
bool ScalarRecord(const Element& e, size_t* stride) {
  bool all_scalar = true;
  *stride = 0;
  for (const auto& p : e.properties) {
    all_scalar &= !p.is_list;
    *stride += TypeSize(p.type);
  }
  return all_scalar;
}

// Face checks and fan triangulation, shared by the binary fast path and the general reader
// (line 0 for binary files).
// An index must be an integer in [0, num_vertices) (ASCII text may hold any number, e.g. 3.3e27).
bool IsVertexIndex(double v, size_t num_vertices) {
  return v >= 0 && v < static_cast<double>(num_vertices) && v == std::floor(v);
}
bool IsFaceLabel(double v) { return v >= 0 && v <= 65535; }

// A value as text: integers as integers, anything else (3.3e27, 0.5, nan) in shortest form; no
// conversion of an out-of-range double to an integer.
std::string ValueText(double v) {
  if (v == std::floor(v) && std::abs(v) < 9e15) return std::to_string(static_cast<int64_t>(v));
  return internal::FormatDouble(v);
}

Status BadVertexIndex(const std::string& file, long line, uint64_t face, double v, size_t num_vertices) {
  return ParseError(file, line,
                    "face " + std::to_string(face) + " refers to vertex " + ValueText(v) + " but there are " +
                        std::to_string(num_vertices) + " vertices");
}

Status BadVertexValue(const std::string& file, long line, uint64_t vertex, const Property& p, double v) {
  const bool coordinate = p.target == Target::kX || p.target == Target::kY || p.target == Target::kZ;
  return ParseError(file, line,
                    "vertex " + std::to_string(vertex) + " has an invalid '" + p.name + "' value " + ValueText(v) +
                        (coordinate ? " (coordinates must be finite floats)" : ""));
}

Status BadFaceLabel(const std::string& file, long line, uint64_t face) {
  return ParseError(file, line, "face " + std::to_string(face) + " label is not in [0, 65535]");
}

// Appends polygon `poly` of face `face` as a triangle fan (an empty polygon adds nothing).
Status AddPolygon(const std::string& file, long line, uint64_t face, const std::vector<uint32_t>& poly, bool with_label,
                  uint16_t label, Mesh* mesh) {
  if (poly.size() < 3 && !poly.empty())
    return ParseError(file, line,
                      "face " + std::to_string(face) + " has " + std::to_string(poly.size()) + " vertices (need >= 3)");
  for (size_t j = 2; j < poly.size(); ++j) {
    mesh->faces.push_back({poly[0], poly[j - 1], poly[j]});
    if (with_label) mesh->face_labels.push_back(label);
  }
  return Status::Ok();
}

// Reads the body element by element into a mesh sized by AllocateVertices.
class BodyReader {
 public:
  BodyReader(const std::string& data, const PlyHeader& h, const std::string& file, Mesh* mesh)
      : file_(file),
        ascii_(h.format == Format::kAscii),
        face_has_label_(FacesHaveLabels(h)),
        mesh_(mesh),
        bin_(data, h.body_pos, h.format == Format::kBinaryBig),
        asc_(data, h.body_pos, h.body_line) {}

  Status Read(const Element& e, bool is_vertex) {
    const bool is_face = e.name == "face";
    size_t stride = 0;
    const bool all_scalar = ScalarRecord(e, &stride);
    // Fast skip of binary elements made only of scalars.
    if (!ascii_ && all_scalar && stride == 0) return Status::Ok();  // no properties: no bytes, no data
    if (!ascii_ && !is_vertex && !is_face && all_scalar) return SkipBinaryScalars(e, stride);
    if (!ascii_ && is_vertex && all_scalar && stride > 0) return ReadBinaryVertices(e, stride);
    if (is_face) ReserveFaces(e);
    if (!ascii_ && is_face) return ReadBinaryFaces(e);
    for (uint64_t k = 0; k < e.count; ++k) SEMSLAM_RETURN_IF_ERROR(ReadRecord(e, k, is_vertex, is_face));
    return Status::Ok();
  }

  // After the last element: an ASCII file must hold nothing but blank lines (more records than
  // the header declares are an error, not ignored). Binary files may carry trailing bytes.
  Status CheckEnd(const PlyHeader& h) {
    if (!ascii_ || !asc_.NextLine()) return Status::Ok();
    if (h.elements.empty()) return ParseError(file_, asc_.line(), "data after the header, which declares no elements");
    const Element& last = h.elements.back();
    const std::string what = last.name == "face"     ? "faces"
                             : last.name == "vertex" ? "vertices"
                                                     : "'" + last.name + "' records";
    return ParseError(file_, asc_.line(), "data after the declared " + std::to_string(last.count) + " " + what);
  }

 private:
  long line() const { return ascii_ ? asc_.line() : 0; }

  // Room for one triangle per face, but never more than the bytes left can hold: a face with a
  // triangle takes at least its minimum record plus three indices.
  void ReserveFaces(const Element& e) {
    uint64_t triangle_bytes = MinRecordBytes(e, ascii_);
    for (const auto& p : e.properties)
      if (p.target == Target::kFaceIndices) triangle_bytes += 3 * (ascii_ ? 2 : TypeSize(p.type));
    const uint64_t left = ascii_ ? asc_.remaining() + 1 : bin_.remaining();
    mesh_->faces.reserve(mesh_->faces.size() + static_cast<size_t>(std::min<uint64_t>(e.count, left / triangle_bytes)));
  }

  Status SkipBinaryScalars(const Element& e, size_t stride) {
    if (stride > 0 && bin_.remaining() / stride < e.count)
      return ParseError(file_, 0,
                        "truncated PLY: element '" + e.name + "' needs " + std::to_string(e.count * stride) +
                            " bytes, " + std::to_string(bin_.remaining()) + " left");
    (void)bin_.Skip(e.count * stride);
    return Status::Ok();
  }

  // Fixed-size vertex records, bounds checked once.
  Status ReadBinaryVertices(const Element& e, size_t stride) {
    if (bin_.remaining() / stride < e.count)
      return ParseError(file_, 0,
                        "truncated PLY: " + std::to_string(e.count) + " vertices need " +
                            std::to_string(e.count * stride) + " bytes, " + std::to_string(bin_.remaining()) + " left");
    const unsigned char* base = bin_.here();
    const bool swap = bin_.swap();
    for (size_t i = 0; i < e.count; ++i) {
      const unsigned char* rec = base + i * stride;
      for (const auto& p : e.properties) {
        if (p.target != Target::kSkip) {
          const double v = DecodeScalar(rec, p.type, swap);
          if (!AssignVertex(mesh_, i, p, v)) return BadVertexValue(file_, 0, i, p, v);
        }
        rec += TypeSize(p.type);
      }
    }
    (void)bin_.Skip(e.count * stride);
    return Status::Ok();
  }

  // Binary faces: raw pointer walk, bounds checked per field.
  Status ReadBinaryFaces(const Element& e) {
    const unsigned char* cur = bin_.here();
    const unsigned char* const end = cur + bin_.remaining();
    const bool swap = bin_.swap();
    const size_t nv = mesh_->vertices.size();
    auto truncated = [&](uint64_t k) {
      return ParseError(file_, 0,
                        "truncated PLY: data ends in face " + std::to_string(k) + " of " + std::to_string(e.count));
    };
    for (uint64_t k = 0; k < e.count; ++k) {
      uint16_t face_label = 0;
      poly_.clear();
      for (const auto& p : e.properties) {
        const size_t cs = TypeSize(p.is_list ? p.count_type : p.type);
        if (static_cast<size_t>(end - cur) < cs) return truncated(k);
        const double first = DecodeScalar(cur, p.is_list ? p.count_type : p.type, swap);
        cur += cs;
        if (!p.is_list) {
          if (p.target == Target::kFaceLabel) {
            if (!IsFaceLabel(first)) return BadFaceLabel(file_, 0, k);
            face_label = static_cast<uint16_t>(first);
          }
          continue;
        }
        if (!(first >= 0) || first > 1e6)
          return ParseError(
              file_, 0, "bad list length " + ValueText(first) + " in face " + std::to_string(k) + " (at most 1000000)");
        const size_t count = static_cast<size_t>(first);
        const size_t is = TypeSize(p.type);
        if (static_cast<size_t>(end - cur) / is < count) return truncated(k);
        if (p.target == Target::kFaceIndices) {
          for (size_t j = 0; j < count; ++j) {
            const double v = DecodeScalar(cur + j * is, p.type, swap);
            if (!IsVertexIndex(v, nv)) return BadVertexIndex(file_, 0, k, v, nv);
            poly_.push_back(static_cast<uint32_t>(v));
          }
        }
        cur += count * is;
      }
      SEMSLAM_RETURN_IF_ERROR(AddPolygon(file_, 0, k, poly_, face_has_label_, face_label, mesh_));
    }
    (void)bin_.Skip(static_cast<size_t>(cur - bin_.here()));
    return Status::Ok();
  }

  Status Truncated(const Element& e, uint64_t k) const {
    if (ascii_)
      return ParseError(file_, asc_.line(),
                        "truncated PLY: element '" + e.name + "' " + std::to_string(k) + " of " +
                            std::to_string(e.count) + " has too few values");
    return ParseError(
        file_, 0,
        "truncated PLY: data ends in element '" + e.name + "' " + std::to_string(k) + " of " + std::to_string(e.count));
  }

  // One value of type t for property p of record k.
  Status ReadValue(const Element& e, uint64_t k, const Property& p, Type t, double* out) {
    if (ascii_) {
      if (!asc_.Read(out, &token_)) {
        if (token_.empty()) return Truncated(e, k);
        return ParseError(file_, asc_.line(),
                          "expected a number for property '" + p.name + "', found '" + token_ + "'");
      }
      return Status::Ok();
    }
    if (!bin_.Read(t, out)) return Truncated(e, k);
    return Status::Ok();
  }

  // A list property of record k: face indices go to poly_, other lists are skipped.
  Status ReadList(const Element& e, uint64_t k, const Property& p) {
    double count_d = 0;
    SEMSLAM_RETURN_IF_ERROR(ReadValue(e, k, p, p.count_type, &count_d));
    if (!(count_d >= 0) || count_d > 1e6 || count_d != std::floor(count_d))
      return ParseError(file_, line(),
                        "bad list length " + ValueText(count_d) + " in element '" + e.name + "' " + std::to_string(k) +
                            " (an integer in [0, 1000000])");
    const size_t count = static_cast<size_t>(count_d);
    double v = 0;
    if (p.target == Target::kFaceIndices) {
      for (size_t j = 0; j < count; ++j) {
        SEMSLAM_RETURN_IF_ERROR(ReadValue(e, k, p, p.type, &v));
        if (!IsVertexIndex(v, mesh_->vertices.size()))
          return BadVertexIndex(file_, line(), k, v, mesh_->vertices.size());
        poly_.push_back(static_cast<uint32_t>(v));
      }
    } else if (!ascii_) {
      if (!bin_.Skip(count * TypeSize(p.type))) return Truncated(e, k);
    } else {
      for (size_t j = 0; j < count; ++j) SEMSLAM_RETURN_IF_ERROR(ReadValue(e, k, p, p.type, &v));
    }
    return Status::Ok();
  }

  // Record k of element e (one line in ASCII), any layout.
  Status ReadRecord(const Element& e, uint64_t k, bool is_vertex, bool is_face) {
    if (ascii_ && !asc_.NextLine())
      return ParseError(file_, asc_.line() + 1,
                        "truncated PLY: expected " + std::to_string(e.count) + " '" + e.name +
                            "' lines, file ends after " + std::to_string(k));
    uint16_t face_label = 0;
    poly_.clear();
    for (const auto& p : e.properties) {
      if (p.is_list) {
        SEMSLAM_RETURN_IF_ERROR(ReadList(e, k, p));
        continue;
      }
      double v = 0;
      SEMSLAM_RETURN_IF_ERROR(ReadValue(e, k, p, p.type, &v));
      if (is_vertex) {
        if (!AssignVertex(mesh_, static_cast<size_t>(k), p, v)) return BadVertexValue(file_, line(), k, p, v);
      } else if (is_face && p.target == Target::kFaceLabel) {
        if (!IsFaceLabel(v)) return BadFaceLabel(file_, line(), k);
        face_label = static_cast<uint16_t>(v);
      }
    }
    if (ascii_ && !asc_.AtLineEnd())
      return ParseError(file_, asc_.line(),
                        "element '" + e.name + "' " + std::to_string(k) + " has more values than its " +
                            std::to_string(e.properties.size()) + " properties");
    if (is_face) SEMSLAM_RETURN_IF_ERROR(AddPolygon(file_, line(), k, poly_, face_has_label_, face_label, mesh_));
    return Status::Ok();
  }

  const std::string& file_;
  const bool ascii_;
  const bool face_has_label_;
  Mesh* mesh_;
  BinaryCursor bin_;
  AsciiCursor asc_;
  std::vector<uint32_t> poly_;
  std::string token_;
};

}  // namespace

Expected<Mesh> ReadPly(const fs::path& path) {
  SEMSLAM_ASSIGN_OR_RETURN(std::string data, ReadFileToString(path));
  const std::string file = path.string();
  SEMSLAM_ASSIGN_OR_RETURN(const PlyHeader header, ParseHeader(data, path));
  SEMSLAM_RETURN_IF_ERROR(CheckElementSizes(header, data.size(), path));
  Mesh mesh;
  const Element* vertex_el = VertexElement(header);
  if (vertex_el != nullptr) SEMSLAM_RETURN_IF_ERROR(AllocateVertices(header, *vertex_el, path, data.size(), &mesh));
  BodyReader body(data, header, file, &mesh);
  for (const auto& e : header.elements) SEMSLAM_RETURN_IF_ERROR(body.Read(e, &e == vertex_el));
  SEMSLAM_RETURN_IF_ERROR(body.CheckEnd(header));
  return mesh;
}

namespace {

template <typename T>
void PutLE(std::string* out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (!HostIsLittleEndian()) std::reverse(b, b + sizeof(T));
  out->append(b, sizeof(T));
}

std::string FormatFloat(float v) {
  if (v == 0) return std::signbit(v) ? "-0" : "0";
  char buf[32];
  auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}

}  // namespace

Status WritePly(const fs::path& path, const Mesh& mesh, const PlyWriteOptions& options) {
  return WritePlyLineSet(path, mesh, {}, options);
}

Status WritePlyLineSet(const fs::path& path, const Mesh& mesh, const std::vector<std::array<uint32_t, 2>>& edges,
                       const PlyWriteOptions& options) {
  SEMSLAM_RETURN_IF_ERROR(mesh.Validate().WithContext("cannot write " + path.string()));
  for (size_t e = 0; e < edges.size(); ++e)
    if (edges[e][0] >= mesh.vertices.size() || edges[e][1] >= mesh.vertices.size())
      return InvalidArgument("cannot write " + path.string() + ": edge " + std::to_string(e) +
                             " names a vertex beyond the " + std::to_string(mesh.vertices.size()) + " vertices");
  for (size_t i = 0; i < mesh.vertices.size(); ++i)
    if (!mesh.vertices[i].allFinite())
      return InvalidArgument("cannot write " + path.string() + ": vertex " + std::to_string(i) + " is not finite");
  const bool ascii = options.encoding == PlyEncoding::kAscii;
  std::string out;
  out += "ply\n";
  out += ascii ? "format ascii 1.0\n" : "format binary_little_endian 1.0\n";
  if (!options.comment.empty()) {
    for (const auto& c : SplitString(options.comment, '\n')) out += "comment " + c + "\n";
  }
  out += "element vertex " + std::to_string(mesh.vertices.size()) + "\n";
  out += "property float x\nproperty float y\nproperty float z\n";
  if (mesh.has_normals()) out += "property float nx\nproperty float ny\nproperty float nz\n";
  if (mesh.has_colors()) out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (mesh.has_labels()) out += "property ushort label\n";
  if (mesh.has_instances()) out += "property uint instance\n";
  if (mesh.has_confidences()) out += "property float confidence\n";
  if (!mesh.faces.empty()) {
    out += "element face " + std::to_string(mesh.faces.size()) + "\n";
    out += "property list uchar int vertex_indices\n";
    if (mesh.has_face_labels()) out += "property ushort label\n";
  }
  if (!edges.empty())
    out += "element edge " + std::to_string(edges.size()) + "\nproperty int vertex1\nproperty int vertex2\n";
  out += "end_header\n";
  const size_t n = mesh.vertices.size();
  if (ascii) {
    for (size_t i = 0; i < n; ++i) {
      const auto& v = mesh.vertices[i];
      out += FormatFloat(v.x()) + " " + FormatFloat(v.y()) + " " + FormatFloat(v.z());
      if (mesh.has_normals())
        out += " " + FormatFloat(mesh.normals[i].x()) + " " + FormatFloat(mesh.normals[i].y()) + " " +
               FormatFloat(mesh.normals[i].z());
      if (mesh.has_colors())
        out += " " + std::to_string(mesh.colors[i][0]) + " " + std::to_string(mesh.colors[i][1]) + " " +
               std::to_string(mesh.colors[i][2]);
      if (mesh.has_labels()) out += " " + std::to_string(mesh.labels[i]);
      if (mesh.has_instances()) out += " " + std::to_string(mesh.instances[i]);
      if (mesh.has_confidences()) out += " " + FormatFloat(mesh.confidences[i]);
      out += "\n";
    }
    for (size_t f = 0; f < mesh.faces.size(); ++f) {
      out += "3 " + std::to_string(mesh.faces[f][0]) + " " + std::to_string(mesh.faces[f][1]) + " " +
             std::to_string(mesh.faces[f][2]);
      if (mesh.has_face_labels()) out += " " + std::to_string(mesh.face_labels[f]);
      out += "\n";
    }
    for (const auto& e : edges) out += std::to_string(e[0]) + " " + std::to_string(e[1]) + "\n";
  } else {
    size_t stride = 12 + (mesh.has_normals() ? 12 : 0) + (mesh.has_colors() ? 3 : 0) + (mesh.has_labels() ? 2 : 0) +
                    (mesh.has_instances() ? 4 : 0) + (mesh.has_confidences() ? 4 : 0);
    out.reserve(out.size() + n * stride + mesh.faces.size() * 15);
    for (size_t i = 0; i < n; ++i) {
      for (int c = 0; c < 3; ++c) PutLE<float>(&out, mesh.vertices[i][c]);
      if (mesh.has_normals())
        for (int c = 0; c < 3; ++c) PutLE<float>(&out, mesh.normals[i][c]);
      if (mesh.has_colors())
        for (int c = 0; c < 3; ++c) out.push_back(static_cast<char>(mesh.colors[i][c]));
      if (mesh.has_labels()) PutLE<uint16_t>(&out, mesh.labels[i]);
      if (mesh.has_instances()) PutLE<uint32_t>(&out, mesh.instances[i]);
      if (mesh.has_confidences()) PutLE<float>(&out, mesh.confidences[i]);
    }
    for (size_t f = 0; f < mesh.faces.size(); ++f) {
      out.push_back(static_cast<char>(3));
      for (int c = 0; c < 3; ++c) PutLE<int32_t>(&out, static_cast<int32_t>(mesh.faces[f][c]));
      if (mesh.has_face_labels()) PutLE<uint16_t>(&out, mesh.face_labels[f]);
    }
    for (const auto& e : edges)
      for (int c = 0; c < 2; ++c) PutLE<int32_t>(&out, static_cast<int32_t>(e[c]));
  }
  return AtomicWriteString(path, out);
}

}  // namespace semslam::io
