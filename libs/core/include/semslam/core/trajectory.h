// Trajectory: time-stamped poses world_from_body, int64 nanosecond stamps, strictly increasing.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "semslam/core/rigid3.h"
#include "semslam/core/status.h"

namespace semslam {

// How a pose is looked up at a stamp the trajectory may not hold exactly (one rule for every
// stage: dataset ground truth per frame, fusion poses from an estimate, evaluation pairs).
// An exact stamp always matches. Otherwise the pose is interpolated between the bracketing poses
// when they are at most max_interpolation_gap_ns apart (0: any gap; kNever: never), and failing
// that the nearest pose is taken when it is at most max_nearest_diff_ns away (0: never).
struct PoseLookup {
  static constexpr int64_t kNever = -1;
  int64_t max_interpolation_gap_ns = kNever;
  int64_t max_nearest_diff_ns = 0;

  static PoseLookup ExactOnly() { return {}; }
  static PoseLookup Interpolated(int64_t max_gap_ns, int64_t max_nearest_diff_ns = 0) {
    return {max_gap_ns, max_nearest_diff_ns};
  }
};

struct StampedPose {
  int64_t t_ns = 0;
  Rigid3d world_from_body;
};

class Trajectory {
 public:
  Trajectory() = default;

  // Appends a pose; fails when t_ns is not greater than the last stamp or the pose is not finite.
  Status Append(int64_t t_ns, const Rigid3d& world_from_body);
  // Builds from unordered poses: sorts by stamp; fails on duplicated stamps or non-finite poses.
  static Expected<Trajectory> FromUnsorted(std::vector<StampedPose> poses);

  size_t size() const { return stamps_.size(); }
  bool empty() const { return stamps_.empty(); }
  int64_t stamp(size_t i) const { return stamps_[i]; }
  const Rigid3d& pose(size_t i) const { return poses_[i]; }
  Rigid3d& mutable_pose(size_t i) { return poses_[i]; }
  const std::vector<int64_t>& stamps() const { return stamps_; }
  const std::vector<Rigid3d>& poses() const { return poses_; }
  int64_t start_ns() const { return stamps_.front(); }
  int64_t end_ns() const { return stamps_.back(); }
  double DurationSeconds() const;

  // Index of the pose with exactly this stamp.
  std::optional<size_t> FindExact(int64_t t_ns) const;
  // Index of the pose whose stamp is nearest to t_ns (O(log n)); nullopt when empty.
  std::optional<size_t> FindNearest(int64_t t_ns) const;
  // SE(3) interpolation (slerp + lerp) between the bracketing poses; nullopt outside
  // [start, end] or when the bracketing gap exceeds max_gap_ns (when max_gap_ns > 0).
  std::optional<Rigid3d> Interpolate(int64_t t_ns, int64_t max_gap_ns = 0) const;
  // The pose at t_ns by `lookup`'s rule (exact, else interpolated, else nearest); nullopt when
  // none applies.
  std::optional<Rigid3d> PoseAt(int64_t t_ns, const PoseLookup& lookup) const;

  // Path length in metres (sum of consecutive translation distances).
  double PathLength() const;
  // Every pose mapped by `a_from_world`: result is a_from_body.
  Trajectory TransformedBy(const Rigid3d& a_from_world) const;
  // Every pose right-multiplied by body_from_sensor: result is world_from_sensor.
  Trajectory RightMultiplied(const Rigid3d& body_from_sensor) const;

 private:
  std::vector<int64_t> stamps_;
  std::vector<Rigid3d> poses_;
};

// The stamp range. Stamps are int64 nanoseconds with |t| <= kMaxAbsStampNs = 2^62 - 1 ns
// (4611686018.427387903 s, 146 years either side of the epoch), so the difference of any two
// stamps fits in int64 and stamp arithmetic cannot overflow. Every reader rejects a stamp outside
// it (naming the file and line), and Trajectory::Append refuses one.
inline constexpr int64_t kMaxAbsStampNs = (int64_t{1} << 62) - 1;
inline bool IsStampInRange(int64_t t_ns) { return t_ns >= -kMaxAbsStampNs && t_ns <= kMaxAbsStampNs; }
// The highest frame number of a dataset without stamps (4611686018: 4.9 years at 30 fps). Its
// stamp FrameIndexToNs(N, fps) is in the stamp range for any fps >= 1, without overflow.
inline constexpr int64_t kMaxFrameNumber = kMaxAbsStampNs / 1000000000LL;

// Seconds <-> nanoseconds. ParseSecondsToNs reads decimal text exactly ("1305031102.175304"
// -> 1305031102175304000) without a round trip through double; fails on malformed text and on
// stamps outside the stamp range.
Expected<int64_t> ParseSecondsToNs(std::string_view text);
// A stamp written as integer nanoseconds (EuRoC's CSVs, imu.csv): decimal digits with an optional
// sign, in the stamp range; fails otherwise.
Expected<int64_t> ParseNanosecondStamp(std::string_view text);
std::string FormatNsAsSeconds(int64_t t_ns, int decimals = 9);
// Stamp of frame `index` for datasets without stamps (docs/conventions.md: frame N -> N / fps s),
// rounded half up to whole nanoseconds in integer arithmetic: frame 3 at 30 fps -> 100000000 ns.
inline int64_t FrameIndexToNs(int64_t index, int64_t frames_per_second = 30) {
  const int64_t num = index * 1000000000LL;
  return num >= 0 ? (num + frames_per_second / 2) / frames_per_second
                  : -((-num + frames_per_second / 2) / frames_per_second);
}
inline double NsToSeconds(int64_t t_ns) { return static_cast<double>(t_ns) * 1e-9; }
inline int64_t SecondsToNs(double seconds) { return static_cast<int64_t>(seconds * 1e9 + (seconds >= 0 ? 0.5 : -0.5)); }

}  // namespace semslam
