// Status and Expected<T>: the error type of every user-reachable failure in semslam.
//
// Library code never calls exit()/abort() on input. A function that can fail on user input
// returns Status or Expected<T>; the message names the file, the line and what was expected,
// e.g. "traj.txt:12: expected 8 numbers (t tx ty tz qx qy qz qw), found 7".
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <variant>

#include "semslam/core/check.h"

namespace semslam {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,     // bad option or bad input value
  kNotFound,            // missing file / folder / key
  kIoError,             // the system failed a read or write (not bad content: that is kParseError)
  kParseError,          // malformed content (file:line in the message)
  kFailedPrecondition,  // input is well-formed but unusable (e.g. no overlapping stamps)
  kAlgorithmFailed,     // the algorithm ran and failed (e.g. tracking lost beyond recovery)
  kCancelled,
  kInternal,
};

const char* StatusCodeName(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // "<code name>: <message>", or "OK".
  std::string ToString() const;
  // Prefixes the message with "context: " (no-op for OK).
  Status WithContext(std::string_view context) const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

Status InvalidArgument(std::string message);
Status NotFound(std::string message);
Status IoError(std::string message);
Status FailedPrecondition(std::string message);
Status AlgorithmFailed(std::string message);
Status Internal(std::string message);
// "file:line: what". line <= 0 omits the line number.
Status ParseError(std::string_view file, long line, std::string_view what);

// Exit code of every tool for a Status (docs/reliability.md): 0 OK; 1 kAlgorithmFailed, kCancelled,
// kInternal; 3 kIoError; 2 every other code (bad usage / bad input). Interrupted runs exit 128 + N.
int ExitCodeFor(const Status& status);

template <typename T>
class [[nodiscard]] Expected {
 public:
  Expected(T value) : data_(std::move(value)) {}  // NOLINT(google-explicit-constructor)
  Expected(Status status) : data_(std::move(status)) {  // NOLINT(google-explicit-constructor)
    SEMSLAM_CHECK_MSG(!std::get<Status>(data_).ok(), "Expected<T> built from an OK status");
  }

  bool ok() const { return std::holds_alternative<T>(data_); }
  explicit operator bool() const { return ok(); }

  const Status& status() const {
    static const Status kOk;
    return ok() ? kOk : std::get<Status>(data_);
  }
  T& value() & { SEMSLAM_CHECK_MSG(ok(), status().message()); return std::get<T>(data_); }
  const T& value() const& { SEMSLAM_CHECK_MSG(ok(), status().message()); return std::get<T>(data_); }
  T&& value() && { SEMSLAM_CHECK_MSG(ok(), status().message()); return std::get<T>(std::move(data_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T&& operator*() && { return std::move(*this).value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

 private:
  std::variant<T, Status> data_;
};

}  // namespace semslam

#define SEMSLAM_CONCAT_INNER(a, b) a##b
#define SEMSLAM_CONCAT(a, b) SEMSLAM_CONCAT_INNER(a, b)

// Returns the Status from the enclosing function when `expr` is not OK.
#define SEMSLAM_RETURN_IF_ERROR(expr)            \
  do {                                           \
    ::semslam::Status semslam_status_ = (expr);  \
    if (!semslam_status_.ok()) return semslam_status_; \
  } while (0)

// SEMSLAM_ASSIGN_OR_RETURN(auto traj, ReadTrajectory(path));
#define SEMSLAM_ASSIGN_OR_RETURN(lhs, expr) \
  SEMSLAM_ASSIGN_OR_RETURN_IMPL(SEMSLAM_CONCAT(semslam_expected_, __LINE__), lhs, expr)
#define SEMSLAM_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                                  \
  if (!tmp.ok()) return tmp.status();                 \
  lhs = std::move(tmp).value()
