#include "semslam/core/trajectory.h"

#include "semslam/core/file_util.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace semslam {
namespace {
bool IsFinitePose(const Rigid3d& p) { return p.rotation.coeffs().allFinite() && p.translation.allFinite(); }
}  // namespace

Status Trajectory::Append(int64_t t_ns, const Rigid3d& world_from_body) {
  if (!IsStampInRange(t_ns))
    return InvalidArgument("stamp " + FormatNsAsSeconds(t_ns) + " s is outside the stamp range (|t| <= " +
                           FormatNsAsSeconds(kMaxAbsStampNs) + " s)");
  if (!IsFinitePose(world_from_body))
    return InvalidArgument("pose at t=" + FormatNsAsSeconds(t_ns) + " s is not finite");
  if (!stamps_.empty() && t_ns <= stamps_.back()) {
    return InvalidArgument("stamp " + FormatNsAsSeconds(t_ns) + " s is not after the previous stamp " +
                           FormatNsAsSeconds(stamps_.back()) + " s (" +
                           (t_ns == stamps_.back() ? "duplicated" : "unsorted") + ")");
  }
  stamps_.push_back(t_ns);
  poses_.push_back(world_from_body);
  return Status::Ok();
}

Expected<Trajectory> Trajectory::FromUnsorted(std::vector<StampedPose> poses) {
  std::stable_sort(poses.begin(), poses.end(),
                   [](const StampedPose& a, const StampedPose& b) { return a.t_ns < b.t_ns; });
  Trajectory out;
  out.stamps_.reserve(poses.size());
  out.poses_.reserve(poses.size());
  for (const auto& p : poses) SEMSLAM_RETURN_IF_ERROR(out.Append(p.t_ns, p.world_from_body));
  return out;
}

// Stamp differences below are plain signed arithmetic: every stored stamp is in the stamp range
// (Append), and a query stamp outside it finds no pose, so no difference overflows.

double Trajectory::DurationSeconds() const {
  return empty() ? 0.0 : static_cast<double>(end_ns() - start_ns()) * 1e-9;
}

std::optional<size_t> Trajectory::FindExact(int64_t t_ns) const {
  auto it = std::lower_bound(stamps_.begin(), stamps_.end(), t_ns);
  if (it == stamps_.end() || *it != t_ns) return std::nullopt;
  return static_cast<size_t>(it - stamps_.begin());
}

std::optional<size_t> Trajectory::FindNearest(int64_t t_ns) const {
  if (stamps_.empty() || !IsStampInRange(t_ns)) return std::nullopt;
  auto it = std::lower_bound(stamps_.begin(), stamps_.end(), t_ns);
  if (it == stamps_.begin()) return 0;
  if (it == stamps_.end()) return stamps_.size() - 1;
  const size_t i = static_cast<size_t>(it - stamps_.begin());
  return stamps_[i] - t_ns < t_ns - stamps_[i - 1] ? i : i - 1;
}

std::optional<Rigid3d> Trajectory::Interpolate(int64_t t_ns, int64_t max_gap_ns) const {
  if (stamps_.empty() || t_ns < stamps_.front() || t_ns > stamps_.back()) return std::nullopt;
  auto it = std::lower_bound(stamps_.begin(), stamps_.end(), t_ns);
  const size_t i = static_cast<size_t>(it - stamps_.begin());
  if (stamps_[i] == t_ns) return poses_[i];
  const int64_t gap = stamps_[i] - stamps_[i - 1];
  if (max_gap_ns > 0 && gap > max_gap_ns) return std::nullopt;
  const double alpha = static_cast<double>(t_ns - stamps_[i - 1]) / static_cast<double>(gap);
  return semslam::Interpolate(poses_[i - 1], poses_[i], alpha);
}

std::optional<Rigid3d> Trajectory::PoseAt(int64_t t_ns, const PoseLookup& lookup) const {
  if (stamps_.empty()) return std::nullopt;
  if (auto exact = FindExact(t_ns)) return poses_[*exact];
  if (lookup.max_interpolation_gap_ns != PoseLookup::kNever) {
    if (auto pose = Interpolate(t_ns, lookup.max_interpolation_gap_ns)) return pose;
  }
  if (lookup.max_nearest_diff_ns > 0) {
    if (auto nearest = FindNearest(t_ns)) {
      if (std::llabs(stamps_[*nearest] - t_ns) <= lookup.max_nearest_diff_ns) return poses_[*nearest];
    }
  }
  return std::nullopt;
}

double Trajectory::PathLength() const {
  double len = 0;
  for (size_t i = 1; i < poses_.size(); ++i) len += TranslationDistance(poses_[i - 1], poses_[i]);
  return len;
}

Trajectory Trajectory::TransformedBy(const Rigid3d& a_from_world) const {
  Trajectory out = *this;
  for (auto& p : out.poses_) p = a_from_world * p;
  return out;
}

Trajectory Trajectory::RightMultiplied(const Rigid3d& body_from_sensor) const {
  Trajectory out = *this;
  for (auto& p : out.poses_) p = p * body_from_sensor;
  return out;
}

namespace {
Status StampRangeError(std::string_view text) {
  return InvalidArgument("timestamp '" + std::string(text) + "' is out of range (stamps lie within +-" +
                         FormatNsAsSeconds(kMaxAbsStampNs) + " s of the epoch)");
}
}  // namespace

Expected<int64_t> ParseSecondsToNs(std::string_view text) {
  size_t i = 0;
  bool negative = false;
  if (i < text.size() && (text[i] == '-' || text[i] == '+')) {
    negative = text[i] == '-';
    ++i;
  }
  int64_t whole = 0;
  size_t digits = 0;
  constexpr int64_t kMaxWhole = kMaxAbsStampNs / 1000000000LL;
  while (i < text.size() && text[i] >= '0' && text[i] <= '9') {
    whole = whole * 10 + (text[i] - '0');
    if (whole > kMaxWhole) return StampRangeError(text);
    ++i;
    ++digits;
  }
  int64_t frac = 0;
  int frac_digits = 0;
  bool round_up = false;
  if (i < text.size() && text[i] == '.') {
    ++i;
    while (i < text.size() && text[i] >= '0' && text[i] <= '9') {
      if (frac_digits < 9) {
        frac = frac * 10 + (text[i] - '0');
        ++frac_digits;
      } else if (frac_digits == 9) {
        round_up = text[i] >= '5';  // round half up on the 10th digit
        ++frac_digits;
      }
      ++i;
      ++digits;
    }
  }
  int exponent = 0;
  if (i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
    // Scientific notation: fall back to long double, which is exact enough for plain exponents.
    try {
      size_t used = 0;
      const long double v = std::stold(std::string(text), &used);
      if (used != text.size() || !std::isfinite(static_cast<double>(v)))
        return InvalidArgument("malformed timestamp '" + std::string(text) + "'");
      // llround of a value outside int64 is undefined (in practice INT64_MIN): reject it.
      const long double ns = v * 1e9L;
      if (!(std::fabs(ns) <= static_cast<long double>(kMaxAbsStampNs)))
        return StampRangeError(text);
      return static_cast<int64_t>(std::llround(ns));
    } catch (...) {
      return InvalidArgument("malformed timestamp '" + std::string(text) + "'");
    }
  }
  (void)exponent;
  if (digits == 0 || i != text.size()) return InvalidArgument("malformed timestamp '" + std::string(text) + "'");
  while (frac_digits < 9) {
    frac *= 10;
    ++frac_digits;
  }
  int64_t ns = whole * 1000000000LL + frac + (round_up ? 1 : 0);
  if (ns > kMaxAbsStampNs) return StampRangeError(text);
  return negative ? -ns : ns;
}

Expected<int64_t> ParseNanosecondStamp(std::string_view text) {
  int64_t ns = 0;
  if (!ParseInt64(std::string(text), &ns))
    return InvalidArgument("expected an integer nanosecond stamp, found '" + std::string(text) + "'");
  if (!IsStampInRange(ns)) return StampRangeError(text);
  return ns;
}

std::string FormatNsAsSeconds(int64_t t_ns, int decimals) {
  const bool negative = t_ns < 0;
  const uint64_t a = negative ? static_cast<uint64_t>(-(t_ns + 1)) + 1 : static_cast<uint64_t>(t_ns);
  const uint64_t whole = a / 1000000000ULL;
  uint64_t frac = a % 1000000000ULL;
  std::string out = (negative ? "-" : "") + std::to_string(whole);
  if (decimals <= 0) return out;
  if (decimals > 9) decimals = 9;
  std::string f = std::to_string(frac);
  f = std::string(9 - f.size(), '0') + f;
  out += "." + f.substr(0, static_cast<size_t>(decimals));
  return out;
}

}  // namespace semslam
