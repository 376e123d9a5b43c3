// Private helpers of libs/io: shortest round-trip number formatting and line reading.
#pragma once

#include <charconv>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

namespace semslam::io::internal {

// Shortest decimal text that parses back to exactly `v` (C++17 to_chars).
inline std::string FormatDouble(double v) {
  if (v == 0) return std::signbit(v) ? "-0" : "0";
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}

// Splits text into lines (LF or CRLF); the last line may lack a newline.
inline std::vector<std::string_view> SplitLines(std::string_view text) {
  std::vector<std::string_view> lines;
  size_t b = 0;
  while (b < text.size()) {
    size_t e = text.find('\n', b);
    if (e == std::string_view::npos) e = text.size();
    std::string_view line = text.substr(b, e - b);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    b = e + 1;
  }
  return lines;
}

// Iterates over the lines of a text (LF or CRLF endings; the last line may lack one) without
// copying them: the same lines as SplitLines, one at a time, so a reader holds one line.
class LineCursor {
 public:
  explicit LineCursor(std::string_view text) : text_(text) {}
  // The next line without its ending; false at the end of the text.
  bool Next(std::string_view* line) {
    if (pos_ >= text_.size()) return false;
    size_t e = text_.find('\n', pos_);
    if (e == std::string_view::npos) e = text_.size();
    *line = text_.substr(pos_, e - pos_);
    if (!line->empty() && line->back() == '\r') line->remove_suffix(1);
    pos_ = e + 1;
    ++line_;
    return true;
  }
  long line() const { return line_; }  // 1-based number of the line Next() returned last

 private:
  std::string_view text_;
  size_t pos_ = 0;
  long line_ = 0;
};

// Trim() on a view: strips " \t\r\n" at both ends.
inline std::string_view TrimView(std::string_view s) {
  const size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string_view::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

// The separators of SplitWhitespace.
inline bool IsFieldSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\v' || c == '\f' || c == '\r'; }

// The fields of one line, one at a time and without copies: whitespace-separated (as
// SplitWhitespace), or comma-separated with each field trimmed (as SplitString(line, ',') +
// Trim) and, unless `keep_trailing_empty`, one trailing empty field dropped. Lets a reader count
// a line's fields and look at the first few without tokenizing a huge line.
class FieldCursor {
 public:
  FieldCursor(std::string_view text, bool comma, bool keep_trailing_empty = false)
      : text_(text), comma_(comma), keep_trailing_empty_(keep_trailing_empty) {}
  bool Next(std::string_view* field) {
    if (!comma_) {
      while (pos_ < text_.size() && IsFieldSpace(text_[pos_])) ++pos_;
      if (pos_ >= text_.size()) return false;
      const size_t b = pos_;
      while (pos_ < text_.size() && !IsFieldSpace(text_[pos_])) ++pos_;
      *field = text_.substr(b, pos_ - b);
      return true;
    }
    if (done_) return false;
    const size_t c = text_.find(',', pos_);
    if (c == std::string_view::npos) {
      done_ = true;
      *field = TrimView(text_.substr(pos_));
      return keep_trailing_empty_ || !(field->empty() && pos_ > 0);  // a trailing comma adds no field
    }
    *field = TrimView(text_.substr(pos_, c - pos_));
    pos_ = c + 1;
    return true;
  }

 private:
  std::string_view text_;
  bool comma_;
  bool keep_trailing_empty_;
  size_t pos_ = 0;
  bool done_ = false;
};

inline size_t CountFields(std::string_view text, bool comma, bool keep_trailing_empty = false) {
  FieldCursor cursor(text, comma, keep_trailing_empty);
  std::string_view f;
  size_t n = 0;
  while (cursor.Next(&f)) ++n;
  return n;
}

// The first `max_fields` fields of a line as strings (all of them when it has fewer).
inline std::vector<std::string> FirstFields(std::string_view text, bool comma, size_t max_fields,
                                            bool keep_trailing_empty = false) {
  std::vector<std::string> out;
  FieldCursor cursor(text, comma, keep_trailing_empty);
  std::string_view f;
  while (out.size() < max_fields && cursor.Next(&f)) out.emplace_back(f);
  return out;
}

// Keeps a quaternion read from text bit-exact when it is already unit to rounding, so that
// write -> read round trips are exact; otherwise normalizes.
inline Eigen::Quaterniond NormalizeReadQuaternion(const Eigen::Quaterniond& q) {
  const double n = q.norm();
  if (std::abs(n - 1.0) <= 4e-16) return q;
  return q.normalized();
}

}  // namespace semslam::io::internal
