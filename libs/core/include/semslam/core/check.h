// The CHECK tier: programmer errors (a violated precondition, an impossible state), not bad input.
//
// semslam has two error tiers (COLMAP's CHECK / THROW_CHECK split is the model):
// - A failure a user can cause (a missing file, a malformed line, an option out of range) returns
//   a Status or Expected<T> naming the file, line and what was expected.
// - A failure only a bug can cause (a null map handed to an integrator, an index past the end of a
//   vector the caller sized) is a SEMSLAM_CHECK. Checks stay on in Release builds; a failed check
//   throws semslam::CheckError with "file:line: check failed: <condition> (<message>)", which every
//   tool main reports as an internal error instead of a crash or a wrong result.
//
//   SEMSLAM_CHECK(map != nullptr);
//   SEMSLAM_CHECK_MSG(index < size, "frame index past the source's end");
//   SEMSLAM_CHECK_EQ(a.size(), b.size());
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace semslam {

// Thrown by a failed SEMSLAM_CHECK. A logic_error: it signals a bug in semslam, never bad input.
class CheckError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

namespace internal {

[[noreturn]] void FailCheck(const char* file, int line, const char* condition, const std::string& message);

template <typename A, typename B>
std::string CheckOperands(const A& a, const B& b) {
  std::ostringstream s;
  s << a << " vs " << b;
  return s.str();
}

}  // namespace internal
}  // namespace semslam

#define SEMSLAM_CHECK(condition)                                                       \
  do {                                                                                 \
    if (!static_cast<bool>(condition)) {                                               \
      ::semslam::internal::FailCheck(__FILE__, __LINE__, #condition, std::string());   \
    }                                                                                  \
  } while (0)

#define SEMSLAM_CHECK_MSG(condition, message)                                          \
  do {                                                                                 \
    if (!static_cast<bool>(condition)) {                                               \
      ::semslam::internal::FailCheck(__FILE__, __LINE__, #condition, (message));       \
    }                                                                                  \
  } while (0)

#define SEMSLAM_CHECK_OP_IMPL(a, b, op)                                                            \
  do {                                                                                             \
    const auto& semslam_check_a_ = (a);                                                            \
    const auto& semslam_check_b_ = (b);                                                            \
    if (!(semslam_check_a_ op semslam_check_b_)) {                                                 \
      ::semslam::internal::FailCheck(__FILE__, __LINE__, #a " " #op " " #b,                        \
                                     ::semslam::internal::CheckOperands(semslam_check_a_, semslam_check_b_)); \
    }                                                                                              \
  } while (0)

#define SEMSLAM_CHECK_EQ(a, b) SEMSLAM_CHECK_OP_IMPL(a, b, ==)
#define SEMSLAM_CHECK_NE(a, b) SEMSLAM_CHECK_OP_IMPL(a, b, !=)
#define SEMSLAM_CHECK_LT(a, b) SEMSLAM_CHECK_OP_IMPL(a, b, <)
#define SEMSLAM_CHECK_LE(a, b) SEMSLAM_CHECK_OP_IMPL(a, b, <=)
#define SEMSLAM_CHECK_GT(a, b) SEMSLAM_CHECK_OP_IMPL(a, b, >)
#define SEMSLAM_CHECK_GE(a, b) SEMSLAM_CHECK_OP_IMPL(a, b, >=)
