#include "semslam/core/trajectory.h"

#include <limits>

#include <gtest/gtest.h>

#include "semslam/core/so3.h"

namespace semslam {
namespace {

TEST(ParseSecondsToNs, ExactDecimalText) {
  EXPECT_EQ(*ParseSecondsToNs("1305031102.175304"), 1305031102175304000LL);
  EXPECT_EQ(*ParseSecondsToNs("1403715273.262142976"), 1403715273262142976LL);
  EXPECT_EQ(*ParseSecondsToNs("0"), 0);
  EXPECT_EQ(*ParseSecondsToNs("1."), 1000000000LL);
  EXPECT_EQ(*ParseSecondsToNs(".5"), 500000000LL);
  EXPECT_EQ(*ParseSecondsToNs("+2.25"), 2250000000LL);
  EXPECT_EQ(*ParseSecondsToNs("-1.5"), -1500000000LL);
  EXPECT_EQ(*ParseSecondsToNs("0.033333"), 33333000LL);
  // The 10th decimal rounds half up; carries propagate into the seconds.
  EXPECT_EQ(*ParseSecondsToNs("0.0000000014"), 1);
  EXPECT_EQ(*ParseSecondsToNs("0.0000000015"), 2);
  EXPECT_EQ(*ParseSecondsToNs("0.00000000149999"), 1);
  EXPECT_EQ(*ParseSecondsToNs("1.9999999995"), 2000000000LL);
  EXPECT_EQ(*ParseSecondsToNs("1.99999999949"), 1999999999LL);
  // Scientific notation (evo writes numpy's "%.18e").
  EXPECT_EQ(*ParseSecondsToNs("1.403715529112143517e+09"), 1403715529112143517LL);
  EXPECT_EQ(*ParseSecondsToNs("1.037359e-01"), 103735900LL);
  EXPECT_EQ(*ParseSecondsToNs("0.000000e+00"), 0);
  // A double round trip would move this stamp: 1305031102.175304 is not representable.
  EXPECT_NE(static_cast<int64_t>(1305031102.175304 * 1e9), 1305031102175304000LL);
}

TEST(ParseSecondsToNs, MalformedTextIsAnError) {
  for (const char* bad : {"", ".", "-", "+", "abc", "1.2.3", "1..2", " 1", "1 ", "1,5", "nan", "inf", "1e", "--1",
                          "0x10", "1.5s", "1e400", "99999999999999999999"}) {
    EXPECT_FALSE(ParseSecondsToNs(bad).ok()) << "'" << bad << "'";
  }
}

TEST(FormatNsAsSeconds, RoundTripsAndDecimals) {
  for (int64_t t : {0LL, 1LL, 999999999LL, 1000000000LL, 1305031102175304000LL, -1LL, -1500000000LL}) {
    EXPECT_EQ(*ParseSecondsToNs(FormatNsAsSeconds(t)), t) << t;
  }
  EXPECT_EQ(FormatNsAsSeconds(1305031102175304000LL, 6), "1305031102.175304");
  EXPECT_EQ(FormatNsAsSeconds(-1500000000LL, 3), "-1.500");
  EXPECT_EQ(FormatNsAsSeconds(42000000000LL, 0), "42");
}

TEST(FrameIndexToNs, ThirtyHzRule) {
  EXPECT_EQ(FrameIndexToNs(0), 0);
  EXPECT_EQ(FrameIndexToNs(1), 33333333);
  EXPECT_EQ(FrameIndexToNs(2), 66666667);
  EXPECT_EQ(FrameIndexToNs(3), 100000000);
  EXPECT_EQ(FrameIndexToNs(30), 1000000000);
  EXPECT_EQ(FrameIndexToNs(599), 19966666667LL);
  EXPECT_EQ(FrameIndexToNs(5, 20), 250000000);
}

Trajectory ThreePoses() {
  Trajectory t;
  EXPECT_TRUE(t.Append(100, Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 0))).ok());
  EXPECT_TRUE(t.Append(200, Rigid3d(ExpSO3(Eigen::Vector3d(0, 0, 1.0)), Eigen::Vector3d(1, 0, 0))).ok());
  EXPECT_TRUE(t.Append(400, Rigid3d(ExpSO3(Eigen::Vector3d(0, 0, 1.0)), Eigen::Vector3d(1, 2, 0))).ok());
  return t;
}

TEST(Trajectory, AppendRejectsUnsortedDuplicatedAndNonFinite) {
  Trajectory t = ThreePoses();
  EXPECT_FALSE(t.Append(400, Rigid3d()).ok());
  EXPECT_FALSE(t.Append(300, Rigid3d()).ok());
  Rigid3d nan;
  nan.translation.x() = std::nan("");
  EXPECT_FALSE(t.Append(500, nan).ok());
  EXPECT_EQ(t.size(), 3u);
  auto u = Trajectory::FromUnsorted({{300, Rigid3d()}, {100, Rigid3d()}, {200, Rigid3d()}});
  ASSERT_TRUE(u.ok());
  EXPECT_EQ(u->stamps(), (std::vector<int64_t>{100, 200, 300}));
  EXPECT_FALSE(Trajectory::FromUnsorted({{300, Rigid3d()}, {300, Rigid3d()}}).ok());
}

TEST(Trajectory, FindExactAndNearest) {
  const Trajectory t = ThreePoses();
  EXPECT_EQ(*t.FindExact(200), 1u);
  EXPECT_FALSE(t.FindExact(201));
  EXPECT_EQ(*t.FindNearest(0), 0u);
  EXPECT_EQ(*t.FindNearest(149), 0u);
  EXPECT_EQ(*t.FindNearest(151), 1u);
  EXPECT_EQ(*t.FindNearest(299), 1u);
  EXPECT_EQ(*t.FindNearest(301), 2u);
  EXPECT_EQ(*t.FindNearest(10000), 2u);
  const size_t tie = *t.FindNearest(150);
  EXPECT_TRUE(tie == 0u || tie == 1u);
  EXPECT_FALSE(Trajectory().FindNearest(5));
}

TEST(Trajectory, Interpolate) {
  const Trajectory t = ThreePoses();
  EXPECT_FALSE(t.Interpolate(99));
  EXPECT_FALSE(t.Interpolate(401));
  EXPECT_LT(TranslationDistance(*t.Interpolate(100), t.pose(0)), 1e-15);
  EXPECT_LT(TranslationDistance(*t.Interpolate(400), t.pose(2)), 1e-15);
  const auto mid = t.Interpolate(150);
  ASSERT_TRUE(mid);
  EXPECT_LT((mid->translation - Eigen::Vector3d(0.5, 0, 0)).norm(), 1e-15);
  EXPECT_NEAR(RotationAngle(mid->rotation), 0.5, 1e-12);
  const auto q = t.Interpolate(250);
  EXPECT_LT((q->translation - Eigen::Vector3d(1, 0.5, 0)).norm(), 1e-15);
  // Gap limit: the 200..400 gap is 200 ns.
  EXPECT_TRUE(t.Interpolate(300, 200));
  EXPECT_FALSE(t.Interpolate(300, 199));
  EXPECT_TRUE(t.Interpolate(400, 1));  // exact stamp needs no gap check
}

TEST(Trajectory, PoseAtFollowsTheLookupRule) {
  Trajectory t;
  ASSERT_TRUE(t.Append(0, Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 0))).ok());
  ASSERT_TRUE(t.Append(100, Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 0, 0))).ok());
  ASSERT_TRUE(t.Append(1000, Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(2, 0, 0))).ok());
  // Exact stamps always match; nothing else does under ExactOnly.
  ASSERT_TRUE(t.PoseAt(100, PoseLookup::ExactOnly()));
  EXPECT_DOUBLE_EQ(t.PoseAt(100, PoseLookup::ExactOnly())->translation.x(), 1.0);
  EXPECT_FALSE(t.PoseAt(50, PoseLookup::ExactOnly()));
  // Interpolation with any gap (0), or only across gaps up to the limit.
  EXPECT_DOUBLE_EQ(t.PoseAt(550, PoseLookup::Interpolated(0))->translation.x(), 1.5);
  EXPECT_DOUBLE_EQ(t.PoseAt(50, PoseLookup::Interpolated(100))->translation.x(), 0.5);
  EXPECT_FALSE(t.PoseAt(550, PoseLookup::Interpolated(100)));
  // Past the gap limit (or outside the coverage) the nearest pose within the tolerance.
  EXPECT_DOUBLE_EQ(t.PoseAt(130, PoseLookup::Interpolated(100, 40))->translation.x(), 1.0);
  EXPECT_FALSE(t.PoseAt(150, PoseLookup::Interpolated(100, 40)));
  EXPECT_DOUBLE_EQ(t.PoseAt(1020, PoseLookup::Interpolated(0, 30))->translation.x(), 2.0);
  EXPECT_FALSE(t.PoseAt(1020, PoseLookup::Interpolated(0)));
  EXPECT_FALSE(Trajectory().PoseAt(0, PoseLookup::Interpolated(0, 1000)));
}

TEST(Trajectory, StampsOutsideTheStampRangeAreRefusedAndFindNoPose) {
  Trajectory t;
  const int64_t lowest = std::numeric_limits<int64_t>::min();
  const Status refused = t.Append(lowest, Rigid3d());
  EXPECT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("outside the stamp range"), std::string::npos) << refused.message();
  EXPECT_FALSE(t.Append(kMaxAbsStampNs + 1, Rigid3d()).ok());
  // The range's two ends: their distance and a lookup between them stay in int64.
  ASSERT_TRUE(t.Append(-kMaxAbsStampNs, Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 0))).ok());
  ASSERT_TRUE(t.Append(kMaxAbsStampNs, Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(2, 0, 0))).ok());
  EXPECT_DOUBLE_EQ(t.DurationSeconds(), 2.0 * static_cast<double>(kMaxAbsStampNs) * 1e-9);
  EXPECT_NEAR(t.PoseAt(0, PoseLookup::Interpolated(0))->translation.x(), 1.0, 1e-9);
  EXPECT_EQ(*t.FindNearest(-1), 0u);
  EXPECT_EQ(*t.FindNearest(1), 1u);
  // A query stamp outside the range (a fuzzer's -2^63 ns once overflowed the nearest-pose
  // difference) finds nothing.
  for (const int64_t q : {lowest, std::numeric_limits<int64_t>::max()}) {
    EXPECT_FALSE(t.FindNearest(q));
    EXPECT_FALSE(t.Interpolate(q));
    EXPECT_FALSE(t.PoseAt(q, PoseLookup::Interpolated(0, std::numeric_limits<int64_t>::max())));
  }
}

TEST(Trajectory, DerivedQuantities) {
  const Trajectory t = ThreePoses();
  EXPECT_DOUBLE_EQ(t.PathLength(), 3.0);
  EXPECT_DOUBLE_EQ(t.DurationSeconds(), 300e-9);
  const Rigid3d shift(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 5));
  EXPECT_EQ(t.TransformedBy(shift).pose(1).translation, Eigen::Vector3d(1, 0, 5));
  const Trajectory r = t.RightMultiplied(shift);
  EXPECT_LT((r.pose(0).translation - Eigen::Vector3d(0, 0, 5)).norm(), 1e-15);
}

}  // namespace
}  // namespace semslam
