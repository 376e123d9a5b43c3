#include "semslam/core/trajectory.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace semslam {
namespace {
bool IsFinitePose(const Rigid3d& p) { return p.rotation.coeffs().allFinite() && p.translation.allFinite(); }
}  // namespace

Status Trajectory::Append(int64_t t_ns, const Rigid3d& world_from_body) {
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

namespace {
// to - from for to >= from, in unsigned arithmetic: stamps may lie anywhere in int64, so the signed
// difference of two of them can overflow (fuzz_dataset_tum: stamps of -2^63 ns and 1.3e18 ns).
uint64_t TrajectoryStampSpan(int64_t from, int64_t to) {
  return static_cast<uint64_t>(to) - static_cast<uint64_t>(from);
}
}  // namespace

double Trajectory::DurationSeconds() const {
  return empty() ? 0.0 : static_cast<double>(TrajectoryStampSpan(start_ns(), end_ns())) * 1e-9;
}

std::optional<size_t> Trajectory::FindExact(int64_t t_ns) const {
  auto it = std::lower_bound(stamps_.begin(), stamps_.end(), t_ns);
  if (it == stamps_.end() || *it != t_ns) return std::nullopt;
  return static_cast<size_t>(it - stamps_.begin());
}

std::optional<size_t> Trajectory::FindNearest(int64_t t_ns) const {
  if (stamps_.empty()) return std::nullopt;
  auto it = std::lower_bound(stamps_.begin(), stamps_.end(), t_ns);
  if (it == stamps_.begin()) return 0;
  if (it == stamps_.end()) return stamps_.size() - 1;
  const size_t i = static_cast<size_t>(it - stamps_.begin());
  return TrajectoryStampSpan(t_ns, stamps_[i]) < TrajectoryStampSpan(stamps_[i - 1], t_ns) ? i : i - 1;
}

std::optional<Rigid3d> Trajectory::Interpolate(int64_t t_ns, int64_t max_gap_ns) const {
  if (stamps_.empty() || t_ns < stamps_.front() || t_ns > stamps_.back()) return std::nullopt;
  auto it = std::lower_bound(stamps_.begin(), stamps_.end(), t_ns);
  const size_t i = static_cast<size_t>(it - stamps_.begin());
  if (stamps_[i] == t_ns) return poses_[i];
  const uint64_t gap = TrajectoryStampSpan(stamps_[i - 1], stamps_[i]);
  if (max_gap_ns > 0 && gap > static_cast<uint64_t>(max_gap_ns)) return std::nullopt;
  const double alpha =
      static_cast<double>(TrajectoryStampSpan(stamps_[i - 1], t_ns)) / static_cast<double>(gap);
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
      const int64_t s = stamps_[*nearest];
      const uint64_t diff = s >= t_ns ? TrajectoryStampSpan(t_ns, s) : TrajectoryStampSpan(s, t_ns);
      if (diff <= static_cast<uint64_t>(lookup.max_nearest_diff_ns)) return poses_[*nearest];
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

Expected<int64_t> ParseSecondsToNs(std::string_view text) {
  size_t i = 0;
  bool negative = false;
  if (i < text.size() && (text[i] == '-' || text[i] == '+')) {
    negative = text[i] == '-';
    ++i;
  }
  int64_t whole = 0;
  size_t digits = 0;
  constexpr int64_t kMaxWhole = std::numeric_limits<int64_t>::max() / 1000000000LL - 1;
  while (i < text.size() && text[i] >= '0' && text[i] <= '9') {
    whole = whole * 10 + (text[i] - '0');
    if (whole > kMaxWhole) return InvalidArgument("timestamp '" + std::string(text) + "' is out of range");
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
      if (!(std::fabs(ns) < 9223372036854775807.0L))
        return InvalidArgument("timestamp '" + std::string(text) + "' is out of range");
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
  return negative ? -ns : ns;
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
