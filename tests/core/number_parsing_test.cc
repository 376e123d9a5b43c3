// Strict number parsing (issue 14): overflow is rejected explicitly (never clamped or wrapped),
// what the formats allow is accepted (subnormals), and a failed parse leaves the output alone.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "semslam/core/file_util.h"
#include "semslam/core/trajectory.h"

namespace semslam {
namespace {

TEST(NumberParsing, ParseDoubleAcceptsSubnormalsAndRejectsOverflow) {
  double v = 0;
  ASSERT_TRUE(ParseDouble("1e-310", &v));  // strtod sets ERANGE for subnormals: not an error
  EXPECT_EQ(v, 1e-310);
  ASSERT_TRUE(ParseDouble("-4.9e-324", &v));
  EXPECT_EQ(v, -std::numeric_limits<double>::denorm_min());
  ASSERT_TRUE(ParseDouble("2.2250738585072014e-308", &v));
  EXPECT_EQ(v, std::numeric_limits<double>::min());
  ASSERT_TRUE(ParseDouble("1e-400", &v));  // underflows to zero: representable, accepted
  EXPECT_EQ(v, 0.0);
  ASSERT_TRUE(ParseDouble("1.7976931348623157e308", &v));
  EXPECT_EQ(v, std::numeric_limits<double>::max());
  for (const char* bad : {"1e309", "-1e309", "1e99999"}) {
    v = 12345;
    EXPECT_FALSE(ParseDouble(bad, &v)) << bad;
    EXPECT_FALSE(ParseDouble(bad, &v, /*allow_non_finite=*/true)) << bad;  // overflow is not "inf"
    EXPECT_EQ(v, 12345) << bad;
  }
  EXPECT_FALSE(ParseDouble("nan", &v));
  EXPECT_FALSE(ParseDouble("inf", &v));
  EXPECT_TRUE(ParseDouble("inf", &v, true));
  EXPECT_TRUE(std::isinf(v));
}

TEST(NumberParsing, ParseInt64RejectsOverflowExplicitly) {
  int64_t v = 0;
  ASSERT_TRUE(ParseInt64("9223372036854775807", &v));
  EXPECT_EQ(v, std::numeric_limits<int64_t>::max());
  ASSERT_TRUE(ParseInt64("-9223372036854775808", &v));
  EXPECT_EQ(v, std::numeric_limits<int64_t>::min());
  for (const char* bad : {"9223372036854775808", "-9223372036854775809", "99999999999999999999", "1e3", "", "12x"}) {
    v = 7;
    EXPECT_FALSE(ParseInt64(bad, &v)) << bad;
    EXPECT_EQ(v, 7) << bad;
  }
}

TEST(NumberParsing, ParseSecondsToNsRejectsStampsOutsideTheStampRange) {
  // 10e9 s = 1e19 ns > INT64_MAX: llround used to return INT64_MIN. The stamp range is tighter,
  // |t| <= 2^62 - 1 ns, so that the difference of two stamps fits int64.
  for (const char* bad : {"10e9", "11e9", "-10e9", "9.3e9", "9223372036.9", "1e300", "9.2e9", "-9.2e9",
                          "4611686018.427387904", "-4611686018.427387904", "4611686019", "4.7e9"}) {
    const auto t = ParseSecondsToNs(bad);
    EXPECT_FALSE(t.ok()) << bad;
    if (!t.ok()) {
      EXPECT_NE(t.status().message().find(bad), std::string::npos) << t.status().message();
      EXPECT_NE(t.status().message().find("out of range"), std::string::npos) << t.status().message();
    }
  }
  EXPECT_EQ(*ParseSecondsToNs("4611686018.427387903"), kMaxAbsStampNs);
  EXPECT_EQ(*ParseSecondsToNs("-4611686018.427387903"), -kMaxAbsStampNs);
  EXPECT_EQ(*ParseSecondsToNs("4.6e9"), 4600000000000000000LL);
  EXPECT_EQ(*ParseSecondsToNs("-4.6e9"), -4600000000000000000LL);
  EXPECT_EQ(*ParseSecondsToNs("1e-310"), 0);
  EXPECT_EQ(*ParseSecondsToNs("1305031102.175304"), 1305031102175304000LL);
}

TEST(NumberParsing, ParseNanosecondStampKeepsTheStampRange) {
  EXPECT_EQ(*ParseNanosecondStamp("1403715273262142976"), 1403715273262142976LL);
  EXPECT_EQ(*ParseNanosecondStamp("4611686018427387903"), kMaxAbsStampNs);
  EXPECT_EQ(*ParseNanosecondStamp("-4611686018427387903"), -kMaxAbsStampNs);
  for (const char* bad : {"4611686018427387904", "-9223372036854775808", "9223372036854775807"}) {
    const auto t = ParseNanosecondStamp(bad);
    ASSERT_FALSE(t.ok()) << bad;
    EXPECT_NE(t.status().message().find(bad), std::string::npos) << t.status().message();
    EXPECT_NE(t.status().message().find("out of range"), std::string::npos) << t.status().message();
  }
  for (const char* bad : {"", "1.5", "1e9", "12x", "99999999999999999999"}) {
    EXPECT_FALSE(ParseNanosecondStamp(bad).ok()) << bad;
  }
  // The range is what keeps stamp arithmetic in int64: the widest difference fits.
  EXPECT_EQ(kMaxAbsStampNs - (-kMaxAbsStampNs), std::numeric_limits<int64_t>::max() - 1);
}

}  // namespace
}  // namespace semslam
