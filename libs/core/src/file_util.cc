#include "semslam/core/file_util.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

namespace semslam {
namespace fs = std::filesystem;

fs::path TemporaryPathFor(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  // Keep the extension last so writers that pick the format by extension (cv::imwrite) work.
  const std::string stem = path.stem().string();
  const std::string tmp_name = "." + stem + ".tmp-" + std::to_string(::getpid()) + "-" +
                               std::to_string(counter++) + path.extension().string();
  return path.parent_path() / tmp_name;
}

Status CommitTemporary(const fs::path& tmp, const fs::path& path) {
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    return IoError("cannot move " + tmp.string() + " to " + path.string() + ": " + ec.message());
  }
  return Status::Ok();
}

Status AtomicWrite(const fs::path& path, const std::function<Status(std::ostream&)>& writer, bool binary) {
  if (path.has_parent_path()) SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(path.parent_path()));
  const fs::path tmp = TemporaryPathFor(path);
  {
    std::ofstream out(tmp, binary ? std::ios::binary | std::ios::trunc : std::ios::trunc);
    if (!out) return IoError("cannot open " + tmp.string() + " for writing: " + std::strerror(errno));
    errno = 0;  // so a failed write below reports its own cause (ENOSPC, EFBIG, ...)
    Status s = writer(out);
    out.flush();
    out.close();
    if (s.ok() && out.fail())
      s = IoError("write to " + path.string() + " failed: " + (errno ? std::strerror(errno) : "disk full?"));
    if (!s.ok()) {
      std::error_code ec;
      fs::remove(tmp, ec);
      return s;
    }
  }
  return CommitTemporary(tmp, path);
}

Status AtomicWriteString(const fs::path& path, const std::string& content) {
  return AtomicWrite(
      path,
      [&](std::ostream& out) {
        out.write(content.data(), static_cast<std::streamsize>(content.size()));
        return Status::Ok();
      },
      true);
}

Expected<std::string> ReadFileToString(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return NotFound(path.string() + ": file does not exist");
  if (fs::is_directory(path, ec)) return InvalidArgument(path.string() + ": is a folder, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return IoError(path.string() + ": cannot open for reading: " + std::strerror(errno));
  // One read into a presized buffer (a stringstream copy is several times slower on big files).
  std::string data;
  const auto size = fs::file_size(path, ec);
  if (!ec) {
    data.resize(static_cast<size_t>(size));
    in.read(data.data(), static_cast<std::streamsize>(size));
    if (in.bad() || static_cast<uintmax_t>(in.gcount()) != size) return IoError(path.string() + ": read failed");
    // A file that grew while reading (or a special file): take the rest too.
    std::ostringstream rest;
    rest << in.rdbuf();
    data += rest.str();
    return data;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return IoError(path.string() + ": read failed");
  return ss.str();
}

Status EnsureDirectory(const fs::path& dir) {
  if (dir.empty()) return Status::Ok();
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return IoError("cannot create folder " + dir.string() + ": " + ec.message());
  if (!fs::is_directory(dir, ec)) return InvalidArgument(dir.string() + " exists and is not a folder");
  return Status::Ok();
}

std::vector<std::string> SplitWhitespace(const std::string& line) {
  // The separators of `istream >> std::string` in the C locale, without a stream per line (a
  // stream's locale set-up cost more than the rest of reading a trajectory file).
  auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\v' || c == '\f' || c == '\r'; };
  std::vector<std::string> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    const size_t begin = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    if (i > begin) out.emplace_back(line, begin, i - begin);
  }
  return out;
}

std::vector<std::string> SplitString(const std::string& text, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : text) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  out.push_back(cur);
  return out;
}

std::string Trim(const std::string& text) {
  const auto b = text.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = text.find_last_not_of(" \t\r\n");
  return text.substr(b, e - b + 1);
}

bool NaturalLess(const std::string& a, const std::string& b) {
  const auto digit = [](char c) { return c >= '0' && c <= '9'; };
  size_t i = 0, j = 0;
  int zeros = 0;  // the first leading-zero difference between equal numbers
  while (i < a.size() && j < b.size()) {
    if (digit(a[i]) && digit(b[j])) {
      size_t ia = i, jb = j;
      while (ia < a.size() && a[ia] == '0') ++ia;
      while (jb < b.size() && b[jb] == '0') ++jb;
      size_t ea = ia, eb = jb;
      while (ea < a.size() && digit(a[ea])) ++ea;
      while (eb < b.size() && digit(b[eb])) ++eb;
      if (ea - ia != eb - jb) return ea - ia < eb - jb;  // more significant digits: larger
      const int c = a.compare(ia, ea - ia, b, jb, eb - jb);
      if (c != 0) return c < 0;
      if (zeros == 0 && (ia - i) != (jb - j)) zeros = (ia - i) < (jb - j) ? -1 : 1;
      i = ea;
      j = eb;
      continue;
    }
    if (a[i] != b[j]) return static_cast<unsigned char>(a[i]) < static_cast<unsigned char>(b[j]);
    ++i;
    ++j;
  }
  if (i < a.size() || j < b.size()) return j < b.size();  // a is a prefix of b
  if (zeros != 0) return zeros < 0;
  return a < b;
}

bool ParseDouble(const std::string& token, double* value, bool allow_non_finite) {
  if (token.empty()) return false;
  // Fast path: std::from_chars and strtod both round correctly, so a whole token that from_chars
  // reads as a normal finite number has the value strtod gives. Everything else (a leading '+',
  // hex, inf/nan, zero, subnormals, out of range) takes strtod's path below, unchanged.
  double fast = 0;
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), fast);
  if (ec == std::errc() && ptr == token.data() + token.size() && std::isnormal(fast)) {
    *value = fast;
    return true;
  }
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(token.c_str(), &end);
  if (end != token.c_str() + token.size()) return false;
  // strtod sets ERANGE on overflow (result +-HUGE_VAL) and on underflow (a subnormal or zero
  // result, e.g. "1e-310"): only overflow is an error; an underflowing value is representable.
  if (errno == ERANGE && std::fabs(v) == HUGE_VAL) return false;
  if (!allow_non_finite && !std::isfinite(v)) return false;
  *value = v;
  return true;
}

bool ParseInt64(const std::string& token, int64_t* value) {
  if (token.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(token.c_str(), &end, 10);
  if (end != token.c_str() + token.size()) return false;
  // Out of range: strtoll clamps to LLONG_MIN/LLONG_MAX and sets ERANGE; the clamped value is
  // never returned.
  if (errno == ERANGE) return false;
  *value = v;
  return true;
}

}  // namespace semslam
