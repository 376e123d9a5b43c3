#include "semslam/core/status.h"

#include <gtest/gtest.h>

namespace semslam {
namespace {

Expected<int> ParsePositive(int v) {
  if (v <= 0) return InvalidArgument("expected a positive value, got " + std::to_string(v));
  return v;
}

Status UsesMacros(int v, int* out) {
  SEMSLAM_ASSIGN_OR_RETURN(*out, ParsePositive(v));
  return Status::Ok();
}

TEST(StatusTest, ParseErrorNamesFileAndLine) {
  const Status s = ParseError("traj.txt", 12, "expected 8 numbers, found 7");
  EXPECT_EQ(s.code(), StatusCode::kParseError);
  EXPECT_EQ(s.message(), "traj.txt:12: expected 8 numbers, found 7");
  EXPECT_EQ(ExitCodeFor(s), 2);
  EXPECT_EQ(ExitCodeFor(AlgorithmFailed("lost")), 1);
  EXPECT_EQ(ExitCodeFor(Status::Ok()), 0);
}

TEST(StatusTest, ExitCodesSeparateBadInputFromSystemFailures) {
  EXPECT_EQ(ExitCodeFor(InvalidArgument("--voxel_size_m must be > 0")), 2);
  EXPECT_EQ(ExitCodeFor(NotFound("a.txt: file does not exist")), 2);
  EXPECT_EQ(ExitCodeFor(FailedPrecondition("no overlapping stamps")), 2);
  EXPECT_EQ(ExitCodeFor(IoError("write to mesh.ply failed: No space left on device")), 3);
  EXPECT_EQ(ExitCodeFor(Internal("bug")), 1);
}

TEST(StatusTest, ExpectedPropagatesThroughMacros) {
  int out = 0;
  EXPECT_TRUE(UsesMacros(3, &out).ok());
  EXPECT_EQ(out, 3);
  const Status s = UsesMacros(-1, &out);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("positive"), std::string::npos);
  EXPECT_EQ(s.WithContext("reading x").message().rfind("reading x: ", 0), 0u);
}


TEST(CheckTest, PassingChecksDoNothing) {
  EXPECT_NO_THROW(SEMSLAM_CHECK(1 + 1 == 2));
  EXPECT_NO_THROW(SEMSLAM_CHECK_MSG(true, "never built"));
  EXPECT_NO_THROW(SEMSLAM_CHECK_LT(1, 2));
  EXPECT_NO_THROW(SEMSLAM_CHECK_EQ(std::string("a"), "a"));
}

TEST(CheckTest, FailedCheckThrowsWithFileLineConditionAndOperands) {
  const int size = 3;
  try {
    SEMSLAM_CHECK_LT(5, size);
    FAIL() << "SEMSLAM_CHECK_LT(5, 3) did not throw";
  } catch (const CheckError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("status_test.cc:"), std::string::npos) << what;
    EXPECT_NE(what.find("check failed: 5 < size"), std::string::npos) << what;
    EXPECT_NE(what.find("(5 vs 3)"), std::string::npos) << what;
  }
  EXPECT_THROW(SEMSLAM_CHECK_MSG(size == 4, "size must be 4"), CheckError);
}

TEST(CheckTest, ExpectedValueOfAnErrorIsAProgrammerError) {
  Expected<int> e = InvalidArgument("bad");
  EXPECT_THROW(e.value(), CheckError);
  EXPECT_THROW((void)Expected<int>(Status::Ok()), CheckError);
}

}  // namespace
}  // namespace semslam
