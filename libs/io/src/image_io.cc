#include "semslam/io/image_io.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "semslam/core/file_util.h"

namespace semslam::io {
namespace fs = std::filesystem;
namespace {

std::string DepthName(int depth) {
  switch (depth) {
    case CV_8U:
      return "8-bit unsigned";
    case CV_8S:
      return "8-bit signed";
    case CV_16U:
      return "16-bit unsigned";
    case CV_16S:
      return "16-bit signed";
    case CV_32S:
      return "32-bit integer";
    case CV_32F:
      return "32-bit float";
    case CV_64F:
      return "64-bit float";
    default:
      return "unknown depth";
  }
}

// ---- container verification (before any decoder sees the bytes) ----

const unsigned char* Bytes(std::string_view b) { return reinterpret_cast<const unsigned char*>(b.data()); }
uint32_t Be32(const unsigned char* p) {
  return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | uint32_t(p[3]);
}
uint16_t Be16(const unsigned char* p) { return static_cast<uint16_t>(p[0] << 8 | p[1]); }

// CRC-32 as PNG defines it (ISO 3309, polynomial 0xEDB88320, reflected), one table lookup a byte.
uint32_t Crc32(const unsigned char* p, size_t n) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) c = table[(c ^ p[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

Status Corrupt(const std::string& name, const std::string& what) { return ParseError(name, 0, what); }

std::string Hex2(unsigned v) {
  char buf[8];
  std::snprintf(buf, sizeof(buf), "%02X", v & 0xFFu);
  return buf;
}

bool IsPngSignature(std::string_view b) { return b.size() >= 8 && b.substr(0, 8) == "\x89PNG\r\n\x1a\n"; }
bool IsJpegSignature(std::string_view b) { return b.size() >= 3 && b.substr(0, 3) == "\xFF\xD8\xFF"; }

struct PfmHeader {
  int width = 0, height = 0, channels = 0;
  bool little_endian = true;
  size_t data_offset = 0;
};

// A PFM file's header: three whitespace-separated tokens ("Pf" or "PF", "<w> <h>", the scale, whose
// sign gives the byte order) and exactly one whitespace byte before the data, which must hold
// width x height x channels floats. Errors (kParseError) name `name`.
Expected<PfmHeader> ParsePfmHeader(std::string_view data, const std::string& name) {
  size_t pos = 0;
  auto next_token = [&](std::string* tok) {
    while (pos < data.size() && std::isspace(static_cast<unsigned char>(data[pos]))) ++pos;
    const size_t b = pos;
    while (pos < data.size() && !std::isspace(static_cast<unsigned char>(data[pos]))) ++pos;
    *tok = std::string(data.substr(b, pos - b));
    return !tok->empty();
  };
  std::string magic, ws, hs, ss;
  if (!next_token(&magic) || (magic != "Pf" && magic != "PF"))
    return Status(StatusCode::kParseError, name + ": not a PFM file (expected 'Pf' or 'PF')");
  int64_t w = 0, h = 0;
  double scale = 0;
  if (!next_token(&ws) || !next_token(&hs) || !ParseInt64(ws, &w) || !ParseInt64(hs, &h) || w <= 0 || h <= 0 ||
      w > (1 << 20) || h > (1 << 20))
    return Status(StatusCode::kParseError, name + ": bad PFM size (expected '<width> <height>')");
  if (!next_token(&ss) || !ParseDouble(ss, &scale) || scale == 0)
    return Status(StatusCode::kParseError, name + ": bad PFM scale (expected a non-zero number)");
  ++pos;  // the single whitespace byte after the scale
  PfmHeader hdr;
  hdr.width = static_cast<int>(w);
  hdr.height = static_cast<int>(h);
  hdr.channels = magic == "PF" ? 3 : 1;
  hdr.little_endian = scale < 0;
  hdr.data_offset = pos;
  const size_t need = static_cast<size_t>(w) * static_cast<size_t>(h) * static_cast<size_t>(hdr.channels) * 4;
  if (pos > data.size() || data.size() - pos < need)
    return Status(StatusCode::kParseError, name + ": truncated PFM (expected " + std::to_string(need) +
                                               " data bytes, found " +
                                               std::to_string(pos > data.size() ? 0 : data.size() - pos) + ")");
  return hdr;
}

bool IsPfmSignature(std::string_view b) {
  return b.size() >= 3 && (b.substr(0, 2) == "Pf" || b.substr(0, 2) == "PF") &&
         std::isspace(static_cast<unsigned char>(b[2]));
}


// IHDR: size, bit depth and colour type (a combination the PNG specification allows).
Status ParsePngHeader(const unsigned char* d, const std::string& name, ImageFileInfo* info) {
  const uint32_t w = Be32(d), h = Be32(d + 4);
  const int bits = d[8], type = d[9];
  if (w == 0 || h == 0 || w > 0x7FFFFFFFu || h > 0x7FFFFFFFu)
    return Corrupt(name, "corrupt PNG: IHDR declares a " + std::to_string(w) + "x" + std::to_string(h) + " image");
  const bool ok_bits = (type == 0 && (bits == 1 || bits == 2 || bits == 4 || bits == 8 || bits == 16)) ||
                       (type == 3 && (bits == 1 || bits == 2 || bits == 4 || bits == 8)) ||
                       ((type == 2 || type == 4 || type == 6) && (bits == 8 || bits == 16));
  if (!ok_bits)
    return Corrupt(name, "corrupt PNG: IHDR declares bit depth " + std::to_string(bits) + " with colour type " +
                             std::to_string(type) + ", which PNG does not allow");
  info->format = "png";
  info->width = static_cast<int>(w);
  info->height = static_cast<int>(h);
  info->bit_depth = bits;
  info->palette = type == 3;
  info->channels = type == 2 ? 3 : type == 4 ? 2 : type == 6 ? 4 : 1;
  return Status::Ok();
}

// Every chunk lies inside the file with a matching CRC; IHDR first, IDAT, IEND last. The image
// data must be able to hold the declared image (deflate expands at most 1032:1), so a header
// that declares far more pixels than the file can hold is rejected before anything allocates.
Status VerifyPng(std::string_view b, const std::string& name, ImageFileInfo* info) {
  const unsigned char* d = Bytes(b);
  const size_t n = b.size();
  size_t pos = 8, idat_bytes = 0;
  bool have_header = false;
  while (true) {
    if (n - pos < 12)
      return Corrupt(name, "truncated PNG: the file ends at byte " + std::to_string(n) + " without an IEND chunk");
    const uint32_t len = Be32(d + pos);
    const std::string type(b.substr(pos + 4, 4));
    if (len > 0x7FFFFFFFu || !std::all_of(type.begin(), type.end(), [](char c) { return std::isalpha(c & 0xFF); }))
      return Corrupt(name, "corrupt PNG: invalid chunk header at byte " + std::to_string(pos));
    if (len > n - pos - 12)
      return Corrupt(name, "truncated PNG: chunk '" + type + "' at byte " + std::to_string(pos) + " declares " +
                               std::to_string(len) + " bytes, the file ends at byte " + std::to_string(n));
    if (Crc32(d + pos + 4, len + 4) != Be32(d + pos + 8 + len))
      return Corrupt(name, "corrupt PNG: CRC mismatch in chunk '" + type + "' at byte " + std::to_string(pos));
    if (!have_header) {
      if (type != "IHDR" || len != 13)
        return Corrupt(name, "corrupt PNG: the first chunk is '" + type + "', expected a 13-byte IHDR");
      SEMSLAM_RETURN_IF_ERROR(ParsePngHeader(d + pos + 8, name, info));
      have_header = true;
    }
    if (type == "IDAT") idat_bytes += len;
    if (type == "IEND") break;
    pos += 12 + static_cast<size_t>(len);
  }
  if (idat_bytes == 0) return Corrupt(name, "corrupt PNG: no image data (IDAT chunk)");
  const double samples = static_cast<double>(info->width) * (info->palette ? 1 : info->channels);
  const double raw_bytes = info->height * (1.0 + std::ceil(samples * info->bit_depth / 8.0));
  if (raw_bytes > 1040.0 * static_cast<double>(idat_bytes) + 65536.0)
    return Corrupt(name, "corrupt PNG: IHDR declares " + std::to_string(info->width) + "x" +
                             std::to_string(info->height) + " pixels, more than its " + std::to_string(idat_bytes) +
                             " bytes of image data can hold");
  return Status::Ok();
}

// Entropy-coded data after an SOS header: up to the next marker (0xFF not followed by a stuffed
// 0x00 or a restart marker). Returns its position, or n when the file ends first.
size_t SkipScanData(const unsigned char* d, size_t pos, size_t n) {
  while (pos < n) {
    const void* ff = std::memchr(d + pos, 0xFF, n - pos);
    if (!ff) return n;
    const size_t q = static_cast<const unsigned char*>(ff) - d;
    if (q + 1 >= n) return n;
    const unsigned char next = d[q + 1];
    if (next == 0x00 || (next >= 0xD0 && next <= 0xD7)) {
      pos = q + 2;
      continue;
    }
    return q;
  }
  return n;
}

// SOF0..SOF15 (not DHT C4, JPG C8, DAC CC): precision, height, width, components.
bool IsStartOfFrame(unsigned m) { return m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC; }

// SOI, then marker segments that lie inside the file, a frame header before the first scan, scan
// data, and an EOI marker (bytes after EOI are ignored, as libjpeg ignores them).
Status VerifyJpeg(std::string_view b, const std::string& name, ImageFileInfo* info) {
  const unsigned char* d = Bytes(b);
  const size_t n = b.size();
  const std::string no_eoi = "truncated JPEG: the file ends at byte " + std::to_string(n) + " without an EOI marker";
  size_t pos = 2;
  bool have_frame = false, have_scan = false;
  while (true) {
    if (pos >= n) return Corrupt(name, no_eoi);
    if (d[pos] != 0xFF)
      return Corrupt(name,
                     "corrupt JPEG: expected a marker at byte " + std::to_string(pos) + ", found 0x" + Hex2(d[pos]));
    while (pos < n && d[pos] == 0xFF) ++pos;  // fill bytes
    if (pos >= n) return Corrupt(name, no_eoi);
    const unsigned m = d[pos++];
    if (m == 0xD9) break;                                 // EOI
    if (m == 0x01 || (m >= 0xD0 && m <= 0xD7)) continue;  // TEM, RSTn: no length
    if (m == 0x00 || m == 0xD8)
      return Corrupt(name, "corrupt JPEG: unexpected marker 0xFF" + Hex2(m) + " at byte " + std::to_string(pos - 2));
    if (n - pos < 2) return Corrupt(name, no_eoi);
    const size_t len = Be16(d + pos);
    if (len < 2)
      return Corrupt(name, "corrupt JPEG: segment 0xFF" + Hex2(m) + " at byte " + std::to_string(pos - 2) +
                               " has length " + std::to_string(len));
    if (len > n - pos)
      return Corrupt(name, "truncated JPEG: segment 0xFF" + Hex2(m) + " at byte " + std::to_string(pos - 2) +
                               " declares " + std::to_string(len) + " bytes, the file ends at byte " +
                               std::to_string(n));
    if (IsStartOfFrame(m) && !have_frame) {
      if (len < 8 || Be16(d + pos + 3) == 0 || Be16(d + pos + 5) == 0 || d[pos + 7] == 0)
        return Corrupt(name, "corrupt JPEG: frame header at byte " + std::to_string(pos - 2) + " declares no pixels");
      info->format = "jpeg";
      info->bit_depth = d[pos + 2];
      info->height = Be16(d + pos + 3);
      info->width = Be16(d + pos + 5);
      info->channels = d[pos + 7];
      have_frame = true;
    }
    pos += len;
    if (m == 0xDA) {  // SOS: scan data follows
      if (!have_frame) return Corrupt(name, "corrupt JPEG: scan before the frame header (SOF)");
      have_scan = true;
      pos = SkipScanData(d, pos, n);
    }
  }
  if (!have_scan) return Corrupt(name, "corrupt JPEG: EOI marker before any image data");
  return Status::Ok();
}

// Existence / folder checks with the image readers' messages, then the file's bytes.
Expected<std::string> ReadImageBytes(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return NotFound(path.string() + ": image file does not exist");
  if (fs::is_directory(path, ec)) return InvalidArgument(path.string() + ": is a folder, expected an image file");
  return ReadFileToString(path);
}

// The file's bytes and the header they were verified against.
struct VerifiedFile {
  std::string bytes;
  ImageFileInfo info;
};

Expected<VerifiedFile> ReadVerified(const fs::path& path) {
  VerifiedFile f;
  SEMSLAM_ASSIGN_OR_RETURN(f.bytes, ReadImageBytes(path));
  if (f.bytes.size() > static_cast<size_t>(std::numeric_limits<int>::max()))
    return InvalidArgument(path.string() + ": image file of " + std::to_string(f.bytes.size()) +
                           " bytes exceeds the 2 GiB limit");
  SEMSLAM_ASSIGN_OR_RETURN(f.info, InspectImageBytes(f.bytes, path.string()));
  return f;
}

// Decodes verified bytes (cv::imdecode: imread's decoders); empty decoder output is an error.
Expected<cv::Mat> Decode(const fs::path& path, const std::string& bytes, int flags) {
  cv::Mat m;
  try {
    m = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8U, const_cast<char*>(bytes.data())), flags);
  } catch (const cv::Exception& e) {
    return Status(StatusCode::kParseError, path.string() + ": cannot decode image: " + e.what());
  }
  if (m.empty())
    return Status(StatusCode::kParseError, path.string() + ": cannot decode image (corrupt or unsupported format)");
  return m;
}

constexpr const char* kNotAnImage = "not an image file (neither PNG nor JPEG, nor another format OpenCV reads)";

Expected<cv::Mat> Load(const fs::path& path, int flags) {
  SEMSLAM_ASSIGN_OR_RETURN(VerifiedFile f, ReadVerified(path));
  auto m = Decode(path, f.bytes, flags);
  if (!m.ok() && f.info.format.empty()) return Corrupt(path.string(), kNotAnImage);
  return m;
}

template <typename T>
Image<T> FromMat(const cv::Mat& m) {
  Image<T> out(m.cols, m.rows, m.channels());
  const size_t row_bytes = static_cast<size_t>(m.cols) * m.channels() * sizeof(T);
  for (int y = 0; y < m.rows; ++y) std::memcpy(out.row(y), m.ptr(y), row_bytes);
  return out;
}

template <typename T>
cv::Mat Wrap(const Image<T>& img, int cv_depth) {
  // cv::Mat header over the image buffer (no copy); callers only read it.
  return cv::Mat(img.height(), img.width(), CV_MAKETYPE(cv_depth, img.channels()), const_cast<T*>(img.data()));
}

Status CheckWritable(const fs::path& path, const char* what, int width, int height) {
  if (width <= 0 || height <= 0)
    return InvalidArgument("cannot write " + path.string() + ": " + what + " image is empty");
  if (path.has_parent_path()) SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(path.parent_path()));
  return Status::Ok();
}

// Encodes in memory (cv::imencode: the bytes cv::imwrite writes) and writes them atomically (a
// temporary beside `path`, renamed into place), so a failed write never leaves a file at `path`.
Status WriteMat(const fs::path& path, const cv::Mat& m, const std::vector<int>& params = {}) {
  const std::string ext = path.extension().string();
  std::string why;
  try {
    if (!cv::haveImageWriter(path.string()))
      return InvalidArgument("cannot write " + path.string() + ": no image encoder for the extension '" + ext +
                             "' (expected .png or .jpg)");
    std::vector<uchar> buf;
    if (cv::imencode(ext, m, buf, params)) {
      return AtomicWrite(
          path,
          [&](std::ostream& out) {
            out.write(reinterpret_cast<const char*>(buf.data()), static_cast<std::streamsize>(buf.size()));
            return Status::Ok();
          },
          true);
    }
  } catch (const cv::Exception& e) {
    why = e.what();
  }
  return IoError("cannot write image " + path.string() + ": " + (why.empty() ? "the encoder failed" : why));
}

bool IsPng(const fs::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".png";
}

std::string ImageTypeName(const ImageFileInfo& info) {
  std::string s = std::to_string(info.bit_depth) + "-bit";
  if (info.palette)
    s += " palette";
  else if (info.channels != 1)
    s += " " + std::to_string(info.channels) + "-channel";
  return s + " image";
}

std::string ExpectedDepth(int width, int height, bool pfm = false) {
  return std::string(pfm ? "expected single-channel PFM depth" : "expected 16-bit depth (CV_16U)") +
         (width > 0 && height > 0 ? " of " + std::to_string(width) + "x" + std::to_string(height) : std::string());
}

}  // namespace

Expected<ImageFileInfo> InspectImageBytes(std::string_view bytes, const std::string& name) {
  ImageFileInfo info;
  if (bytes.empty()) return Corrupt(name, "empty file, expected an image");
  if (IsPngSignature(bytes)) {
    SEMSLAM_RETURN_IF_ERROR(VerifyPng(bytes, name, &info));
  } else if (IsJpegSignature(bytes)) {
    SEMSLAM_RETURN_IF_ERROR(VerifyJpeg(bytes, name, &info));
  } else if (IsPfmSignature(bytes)) {
    SEMSLAM_ASSIGN_OR_RETURN(const PfmHeader hdr, ParsePfmHeader(bytes, name));
    info.format = "pfm";
    info.width = hdr.width;
    info.height = hdr.height;
    info.channels = hdr.channels;
    info.bit_depth = 32;
  }
  return info;
}

Expected<ImageFileInfo> InspectImageFile(const fs::path& path) {
  SEMSLAM_ASSIGN_OR_RETURN(std::string bytes, ReadImageBytes(path));
  SEMSLAM_ASSIGN_OR_RETURN(ImageFileInfo info, InspectImageBytes(bytes, path.string()));
  bool known = !info.format.empty();
  if (!known) {
    try {
      known = cv::haveImageReader(path.string());
    } catch (const cv::Exception&) {
      known = false;
    }
  }
  if (!known) return Corrupt(path.string(), kNotAnImage);
  return info;
}

Status CheckDepthFormat(const fs::path& path, const ImageFileInfo& info, int width, int height) {
  const bool sized = width > 0 && height > 0;
  const std::string expected = ExpectedDepth(width, height, info.format == "pfm");
  if (info.format.empty()) return Status::Ok();  // no header parsed: the decoded image is checked
  if (info.format == "jpeg")
    return InvalidArgument(path.string() + ": JPEG image (" + ImageTypeName(info) + "), " + expected + " in a PNG");
  if (info.format == "pfm" && info.channels != 1)
    return InvalidArgument(path.string() + ": " + std::to_string(info.channels) +
                           "-channel PFM, expected single-channel depth in metres");
  if (info.format != "pfm" && (info.bit_depth != 16 || info.channels != 1 || info.palette))
    return InvalidArgument(path.string() + ": " + ImageTypeName(info) + ", " + expected);
  if (sized && (info.width != width || info.height != height))
    return InvalidArgument(path.string() + ": image is " + std::to_string(info.width) + "x" +
                           std::to_string(info.height) + ", " + expected);
  return Status::Ok();
}

Expected<ColorImage> ReadColorImage(const fs::path& path) {
  SEMSLAM_ASSIGN_OR_RETURN(cv::Mat m, Load(path, cv::IMREAD_UNCHANGED));
  if (m.depth() == CV_16U) m.convertTo(m, CV_8U, 1.0 / 257.0);
  if (m.depth() != CV_8U)
    return InvalidArgument(path.string() + ": expected an 8-bit colour image, found " + DepthName(m.depth()));
  cv::Mat rgb;
  switch (m.channels()) {
    case 1:
      cv::cvtColor(m, rgb, cv::COLOR_GRAY2RGB);
      break;
    case 3:
      cv::cvtColor(m, rgb, cv::COLOR_BGR2RGB);
      break;
    case 4:
      cv::cvtColor(m, rgb, cv::COLOR_BGRA2RGB);
      break;
    default:
      return InvalidArgument(path.string() + ": unsupported number of channels " + std::to_string(m.channels()));
  }
  return FromMat<uint8_t>(rgb);
}

Expected<GrayImage> ReadGrayImage(const fs::path& path) {
  SEMSLAM_ASSIGN_OR_RETURN(cv::Mat m, Load(path, cv::IMREAD_UNCHANGED));
  if (m.depth() == CV_16U) m.convertTo(m, CV_8U, 1.0 / 257.0);
  if (m.depth() != CV_8U)
    return InvalidArgument(path.string() + ": expected an 8-bit image, found " + DepthName(m.depth()));
  cv::Mat gray;
  switch (m.channels()) {
    case 1:
      gray = m;
      break;
    case 3:
      cv::cvtColor(m, gray, cv::COLOR_BGR2GRAY);
      break;
    case 4:
      cv::cvtColor(m, gray, cv::COLOR_BGRA2GRAY);
      break;
    default:
      return InvalidArgument(path.string() + ": unsupported number of channels " + std::to_string(m.channels()));
  }
  return FromMat<uint8_t>(gray);
}

Expected<RawDepthImage> ReadRawDepthPng(const fs::path& path, int width, int height) {
  // The header is checked before decoding; the decoded image again (formats without a header
  // check, and what the decoder made of the file).
  SEMSLAM_ASSIGN_OR_RETURN(VerifiedFile f, ReadVerified(path));
  SEMSLAM_RETURN_IF_ERROR(CheckDepthFormat(path, f.info, width, height));
  auto decoded = Decode(path, f.bytes, cv::IMREAD_UNCHANGED | cv::IMREAD_ANYDEPTH);
  if (!decoded.ok() && f.info.format.empty()) return Corrupt(path.string(), kNotAnImage);
  SEMSLAM_ASSIGN_OR_RETURN(cv::Mat m, std::move(decoded));
  if (m.depth() != CV_16U || m.channels() != 1)
    return InvalidArgument(path.string() + ": " + DepthName(m.depth()) + " image with " + std::to_string(m.channels()) +
                           " channel(s), " + ExpectedDepth(width, height));
  if (width > 0 && height > 0 && (m.cols != width || m.rows != height))
    return InvalidArgument(path.string() + ": image is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                           ", " + ExpectedDepth(width, height));
  return FromMat<uint16_t>(m);
}

Expected<DepthImage> ReadDepthPng(const fs::path& path, double units_per_metre,
                                  const std::vector<uint16_t>& invalid_raw) {
  if (!(units_per_metre > 0))
    return InvalidArgument("depth units per metre must be > 0 (reading " + path.string() + ")");
  SEMSLAM_ASSIGN_OR_RETURN(RawDepthImage raw, ReadRawDepthPng(path));
  return DepthFromRaw(raw, units_per_metre, invalid_raw);
}

Expected<DepthImage> ReadDepthPfm(const fs::path& path, int width, int height) {
  SEMSLAM_ASSIGN_OR_RETURN(DepthImage d, ReadFloatPfm(path));
  ImageFileInfo info;
  info.format = "pfm";
  info.width = d.width();
  info.height = d.height();
  info.channels = d.channels();
  info.bit_depth = 32;
  SEMSLAM_RETURN_IF_ERROR(CheckDepthFormat(path, info, width, height));
  for (size_t i = 0; i < d.num_pixels(); ++i)
    if (!(std::isfinite(d.data()[i]) && d.data()[i] > 0)) d.data()[i] = 0.0f;
  return d;
}

Expected<LabelImage> ReadLabelPng(const fs::path& path) {
  SEMSLAM_ASSIGN_OR_RETURN(cv::Mat m, Load(path, cv::IMREAD_UNCHANGED | cv::IMREAD_ANYDEPTH));
  if (m.channels() != 1)
    return InvalidArgument(path.string() + ": expected a single-channel label image, found " +
                           std::to_string(m.channels()) + " channels");
  if (m.depth() == CV_8U) m.convertTo(m, CV_16U);
  if (m.depth() != CV_16U)
    return InvalidArgument(path.string() + ": expected an 8- or 16-bit label image, found " + DepthName(m.depth()));
  return FromMat<uint16_t>(m);
}

Status WriteColorImage(const fs::path& path, const ColorImage& rgb) {
  SEMSLAM_RETURN_IF_ERROR(CheckWritable(path, "colour", rgb.width(), rgb.height()));
  if (rgb.channels() != 3)
    return InvalidArgument("cannot write " + path.string() + ": colour image must have 3 channels, has " +
                           std::to_string(rgb.channels()));
  cv::Mat bgr;
  cv::cvtColor(Wrap(rgb, CV_8U), bgr, cv::COLOR_RGB2BGR);
  return WriteMat(path, bgr);
}

Status WriteGrayImage(const fs::path& path, const GrayImage& gray) {
  SEMSLAM_RETURN_IF_ERROR(CheckWritable(path, "grey", gray.width(), gray.height()));
  if (gray.channels() != 1)
    return InvalidArgument("cannot write " + path.string() + ": grey image must have 1 channel");
  return WriteMat(path, Wrap(gray, CV_8U));
}

Status WriteRawDepthPng(const fs::path& path, const RawDepthImage& raw) {
  SEMSLAM_RETURN_IF_ERROR(CheckWritable(path, "depth", raw.width(), raw.height()));
  if (raw.channels() != 1) return InvalidArgument("cannot write " + path.string() + ": depth must have 1 channel");
  if (!IsPng(path)) return InvalidArgument("cannot write " + path.string() + ": 16-bit images must be .png");
  return WriteMat(path, Wrap(raw, CV_16U));
}

Status WriteDepthPng(const fs::path& path, const DepthImage& depth, double units_per_metre) {
  if (!(units_per_metre > 0))
    return InvalidArgument("depth units per metre must be > 0 (writing " + path.string() + ")");
  return WriteRawDepthPng(path, DepthToRaw(depth, units_per_metre));
}

Status WriteLabelPng(const fs::path& path, const LabelImage& labels) {
  SEMSLAM_RETURN_IF_ERROR(CheckWritable(path, "label", labels.width(), labels.height()));
  if (labels.channels() != 1) return InvalidArgument("cannot write " + path.string() + ": labels must have 1 channel");
  if (!IsPng(path)) return InvalidArgument("cannot write " + path.string() + ": 16-bit images must be .png");
  return WriteMat(path, Wrap(labels, CV_16U));
}

// PFM: "Pf" (1 channel) or "PF" (3 channels), "<w> <h>", scale (negative = little-endian),
// then rows bottom to top as 32-bit floats.
Status WriteFloatPfm(const fs::path& path, const Image<float>& image) {
  SEMSLAM_RETURN_IF_ERROR(CheckWritable(path, "float", image.width(), image.height()));
  if (image.channels() != 1 && image.channels() != 3)
    return InvalidArgument("cannot write " + path.string() + ": PFM holds 1 or 3 channels, image has " +
                           std::to_string(image.channels()));
  return AtomicWrite(
      path,
      [&](std::ostream& out) {
        out << (image.channels() == 3 ? "PF" : "Pf") << "\n" << image.width() << " " << image.height() << "\n-1\n";
        const size_t row_floats = static_cast<size_t>(image.width()) * image.channels();
        std::vector<char> buf(row_floats * 4);
        for (int y = image.height() - 1; y >= 0; --y) {
          const float* r = image.row(y);
          for (size_t i = 0; i < row_floats; ++i) {
            uint32_t bits;
            std::memcpy(&bits, &r[i], 4);
            for (int b = 0; b < 4; ++b) buf[i * 4 + b] = static_cast<char>((bits >> (8 * b)) & 0xff);
          }
          out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
        }
        return Status::Ok();
      },
      true);
}

Expected<Image<float>> ReadFloatPfm(const fs::path& path) {
  SEMSLAM_ASSIGN_OR_RETURN(std::string data, ReadFileToString(path));
  SEMSLAM_ASSIGN_OR_RETURN(const PfmHeader hdr, ParsePfmHeader(data, path.string()));
  const int64_t w = hdr.width, h = hdr.height;
  const int channels = hdr.channels;
  const bool little = hdr.little_endian;
  const size_t pos = hdr.data_offset;
  Image<float> out(static_cast<int>(w), static_cast<int>(h), channels);
  const size_t row_floats = static_cast<size_t>(w) * channels;
  const auto* src = reinterpret_cast<const unsigned char*>(data.data() + pos);
  for (int64_t fy = 0; fy < h; ++fy) {
    float* r = out.row(static_cast<int>(h - 1 - fy));
    for (size_t i = 0; i < row_floats; ++i) {
      const unsigned char* p = src + (fy * row_floats + i) * 4;
      uint32_t bits = little ? (uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24)
                             : (uint32_t(p[3]) | uint32_t(p[2]) << 8 | uint32_t(p[1]) << 16 | uint32_t(p[0]) << 24);
      std::memcpy(&r[i], &bits, 4);
    }
  }
  return out;
}

}  // namespace semslam::io
