// File helpers: atomic writes (temporary file in the same folder, then rename) so an
// interrupted run never leaves a truncated file that looks complete.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "semslam/core/status.h"

namespace semslam {

// Writes through `writer` into "<path>.tmp-<pid>-<n>" and renames it to `path` when the writer
// returns OK and the stream is good; otherwise removes the temporary and returns the error.
Status AtomicWrite(const std::filesystem::path& path,
                   const std::function<Status(std::ostream&)>& writer, bool binary = false);
Status AtomicWriteString(const std::filesystem::path& path, const std::string& content);

// A temporary path beside `path` for writers that need a file name (e.g. cv::imwrite), and the
// rename that commits it.
std::filesystem::path TemporaryPathFor(const std::filesystem::path& path);
Status CommitTemporary(const std::filesystem::path& tmp, const std::filesystem::path& path);

Expected<std::string> ReadFileToString(const std::filesystem::path& path);
// Creates the folder (and parents); error names the folder.
Status EnsureDirectory(const std::filesystem::path& dir);

// Splits on any whitespace.
std::vector<std::string> SplitWhitespace(const std::string& line);
std::vector<std::string> SplitString(const std::string& text, char sep);
std::string Trim(const std::string& text);
// "Natural" name order, as file browsers sort: runs of digits compare as numbers ("2.5" < "10.5",
// "img9" < "img10"), everything else byte by byte; of two equal numbers the one with fewer leading
// zeros comes first, and names that compare equal so fall back to plain byte order. A strict weak
// order on any strings.
bool NaturalLess(const std::string& a, const std::string& b);
// Strict number parsing: the whole token must be consumed; rejects nan/inf unless allowed and
// values that overflow a double ("1e999", even with allow_non_finite); accepts subnormals
// ("1e-310") and values that underflow to zero. On failure *value is unchanged.
bool ParseDouble(const std::string& token, double* value, bool allow_non_finite = false);
// Decimal int64; rejects values outside [INT64_MIN, INT64_MAX] (never clamps). *value unchanged
// on failure.
bool ParseInt64(const std::string& token, int64_t* value);

}  // namespace semslam
