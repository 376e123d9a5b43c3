// TsdfWeighting: the one TSDF measurement weight (base weight x drop-off behind the surface).
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "semslam/core/check.h"
#include "semslam/mapping/weighting.h"

namespace semslam::mapping {
namespace {

constexpr float kVoxel = 0.05f, kTrunc = 0.2f;

TEST(Weighting, BaseWeightIsConstantOrInverseSquareDepth) {
  const TsdfWeighting constant(WeightingMode::kConstant, true, kVoxel, kTrunc);
  const TsdfWeighting inverse(WeightingMode::kInverseSquareDepth, true, kVoxel, kTrunc);
  EXPECT_TRUE(constant.constant_base());
  EXPECT_FALSE(inverse.constant_base());
  for (float d : {0.25f, 0.5f, 1.0f, 2.0f, 4.0f}) {
    EXPECT_EQ(constant.BaseWeight(d), 1.0f) << d;
    EXPECT_FLOAT_EQ(inverse.BaseWeight(d), 1.0f / (d * d)) << d;
  }
  EXPECT_EQ(inverse.BaseWeight(2.0f), 0.25f);
  EXPECT_EQ(inverse.BaseWeight(0.5f), 4.0f);
}

TEST(Weighting, DropoffIsLinearFromOneVoxelBehindToTheTruncation) {
  const TsdfWeighting w(WeightingMode::kConstant, true, kVoxel, kTrunc);
  ASSERT_TRUE(w.dropoff());
  EXPECT_EQ(w.dropoff_start(), -kVoxel);
  EXPECT_FLOAT_EQ(w.dropoff_slope(), 1.0f / (kTrunc - kVoxel));
  // In front of the surface (also far in front: space carving) and up to one voxel behind: 1.
  for (float sdf : {1.0f, 0.3f, kTrunc, 0.0f, -0.01f, -kVoxel}) EXPECT_EQ(w.Dropoff(sdf), 1.0f) << sdf;
  // Behind: linear, 0.5 half-way between -voxel and -truncation, 0 at -truncation and beyond.
  EXPECT_FLOAT_EQ(w.Dropoff(-0.125f), 0.5f);
  EXPECT_FLOAT_EQ(w.Dropoff(-0.08f), (kTrunc - 0.08f) / (kTrunc - kVoxel));
  EXPECT_EQ(w.Dropoff(-kTrunc), 0.0f);
  EXPECT_EQ(w.Dropoff(-0.3f), 0.0f);
  // Monotone behind the surface.
  float last = 1.0f;
  for (int i = 0; i <= 100; ++i) {
    const float sdf = -kVoxel - (kTrunc - kVoxel) * static_cast<float>(i) / 100.0f;
    const float f = w.Dropoff(sdf);
    EXPECT_LE(f, last) << sdf;
    EXPECT_GE(f, 0.0f);
    last = f;
  }
}

TEST(Weighting, WeightIsBaseTimesDropoff) {
  const TsdfWeighting w(WeightingMode::kInverseSquareDepth, true, kVoxel, kTrunc);
  EXPECT_FLOAT_EQ(w.Weight(2.0f, -0.125f), 0.25f * 0.5f);
  EXPECT_EQ(w.Weight(2.0f, 0.1f), 0.25f);
  EXPECT_EQ(w.Weight(2.0f, -kTrunc), 0.0f);
  // A merged ray's summed base weight gets the same drop-off.
  EXPECT_FLOAT_EQ(w.ApplyDropoff(3.0f, -0.125f), 1.5f);
  EXPECT_EQ(w.ApplyDropoff(3.0f, 0.0f), 3.0f);
}

TEST(Weighting, DropoffOffWhenNotAskedOrTheBandIsOneVoxel) {
  const TsdfWeighting off(WeightingMode::kConstant, false, kVoxel, kTrunc);
  EXPECT_FALSE(off.dropoff());
  EXPECT_EQ(off.dropoff_slope(), 0.0f);
  EXPECT_EQ(off.Dropoff(-0.15f), 1.0f);
  EXPECT_EQ(off.DropoffByReciprocal(-0.15f), 1.0f);
  const TsdfWeighting narrow(WeightingMode::kConstant, true, kVoxel, kVoxel);
  EXPECT_FALSE(narrow.dropoff());
  EXPECT_EQ(narrow.Dropoff(-kVoxel * 0.99f), 1.0f);
}

TEST(Weighting, ReciprocalEvaluationAgreesWithTheDivision) {
  for (WeightingMode mode : {WeightingMode::kConstant, WeightingMode::kInverseSquareDepth}) {
    const TsdfWeighting w(mode, true, 0.03f, 0.12f);
    for (int i = 0; i <= 1000; ++i) {
      const float sdf = 0.2f - 0.4f * static_cast<float>(i) / 1000.0f;
      const float exact = w.Dropoff(sdf), fast = w.DropoffByReciprocal(sdf);
      EXPECT_NEAR(fast, exact, 4.0f * std::numeric_limits<float>::epsilon()) << sdf;
      EXPECT_NEAR(w.ApplyDropoffByReciprocal(w.BaseWeight(1.7f), sdf), w.Weight(1.7f, sdf),
                  4.0f * std::numeric_limits<float>::epsilon() * w.BaseWeight(1.7f))
          << sdf;
    }
    EXPECT_EQ(w.DropoffByReciprocal(-0.12f), 0.0f);
    EXPECT_EQ(w.DropoffByReciprocal(-0.03f), 1.0f);
  }
}

TEST(Weighting, NamesRoundTripAndBadParametersAreProgrammerErrors) {
  for (WeightingMode m : {WeightingMode::kConstant, WeightingMode::kInverseSquareDepth}) {
    auto parsed = ParseWeightingMode(WeightingModeName(m));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, m);
  }
  auto bad = ParseWeightingMode("linear");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("inverse_square_depth"), std::string::npos);
  EXPECT_THROW(TsdfWeighting(WeightingMode::kConstant, true, 0.0f, kTrunc), CheckError);
  EXPECT_THROW(TsdfWeighting(WeightingMode::kConstant, true, kVoxel, -1.0f), CheckError);
}

}  // namespace
}  // namespace semslam::mapping
