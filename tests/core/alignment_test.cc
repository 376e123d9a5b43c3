#include "semslam/core/alignment.h"

#include <random>

#include <gtest/gtest.h>

namespace semslam {
namespace {

std::vector<Eigen::Vector3d> RandomPoints(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::vector<Eigen::Vector3d> p(n);
  for (auto& x : p) x = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return p;
}

TEST(UmeyamaAlignment, RecoversAnExactSimilarity) {
  const Sim3d truth(1.7, Eigen::Quaterniond(Eigen::AngleAxisd(0.8, Eigen::Vector3d(1, 2, 3).normalized())),
                    Eigen::Vector3d(0.3, -4, 2));
  const auto x = RandomPoints(20, 1);
  std::vector<Eigen::Vector3d> y;
  for (const auto& p : x) y.push_back(truth * p);
  const auto sim = UmeyamaAlignment(x, y, /*with_scale=*/true);
  ASSERT_TRUE(sim.ok()) << sim.status().message();
  EXPECT_NEAR(sim->scale, 1.7, 1e-12);
  EXPECT_LT(sim->rotation.angularDistance(truth.rotation), 1e-12);
  EXPECT_LT((sim->translation - truth.translation).norm(), 1e-11);
  // Without scale the best rigid fit keeps scale 1.
  const auto se3 = UmeyamaAlignment(x, y, /*with_scale=*/false);
  ASSERT_TRUE(se3.ok());
  EXPECT_EQ(se3->scale, 1.0);
}

TEST(UmeyamaAlignment, DegenerateInputsSayWhy) {
  const std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}};
  const auto collinear = UmeyamaAlignment(line, line, /*with_scale=*/false, /*require_rotation=*/true);
  ASSERT_FALSE(collinear.ok());
  EXPECT_EQ(collinear.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(collinear.status().message().find("collinear"), std::string::npos) << collinear.status().message();
  // Scale of collinear points is well defined when the rotation is not asked for.
  std::vector<Eigen::Vector3d> doubled;
  for (const auto& p : line) doubled.push_back(2.0 * p);
  const auto scale = UmeyamaAlignment(line, doubled, /*with_scale=*/true, /*require_rotation=*/false);
  ASSERT_TRUE(scale.ok()) << scale.status().message();
  EXPECT_NEAR(scale->scale, 2.0, 1e-12);
  const std::vector<Eigen::Vector3d> same(4, Eigen::Vector3d(1, 2, 3));
  const auto coincide = UmeyamaAlignment(same, line, /*with_scale=*/true, /*require_rotation=*/false);
  ASSERT_FALSE(coincide.ok());
  EXPECT_NE(coincide.status().message().find("coincide"), std::string::npos) << coincide.status().message();
  const auto too_few = UmeyamaAlignment({{0, 0, 0}, {1, 0, 0}}, {{0, 0, 0}, {1, 0, 0}}, false);
  ASSERT_FALSE(too_few.ok());
  EXPECT_NE(too_few.status().message().find("need at least 3, have 2"), std::string::npos);
}

}  // namespace
}  // namespace semslam
