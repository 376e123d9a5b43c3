// The integrator interface: the factory, programmer-error checks and the shared weighting as seen in
// the fused maps of every integrator.
#include <cmath>

#include <gtest/gtest.h>

#include "analytic_scene.h"
#include "semslam/core/check.h"
#include "semslam/mapping/integrator.h"
#include "semslam/mapping/tsdf_map.h"
#include "semslam/mapping/weighting.h"

namespace semslam::mapping {
namespace {

constexpr IntegratorType kAllTypes[] = {IntegratorType::kSimple, IntegratorType::kMerged, IntegratorType::kFast,
                                        IntegratorType::kProjective};

TEST(IntegratorInterface, FactoryMakesTheIntegratorTheOptionsName) {
  for (IntegratorType type : kAllTypes) {
    IntegratorOptions o;
    o.type = type;
    const auto made = MakeTsdfIntegrator(o);
    ASSERT_NE(made, nullptr);
    EXPECT_EQ(made->type(), type);
    TsdfIntegrator owner(o);
    EXPECT_EQ(owner.integrator().type(), type);
    EXPECT_EQ(owner.options().type, type);
  }
}

TEST(IntegratorInterface, ProgrammerErrorsAreChecks) {
  const Scene scene;
  const RenderedFrame f = Render(scene, ViewPoses()[0]);
  TsdfIntegrator integrator(IntegratorOptions{});
  EXPECT_THROW(integrator.Integrate(InputOf(f), nullptr), CheckError);
  TsdfMap map(0.05);
  FrameInput no_depth = InputOf(f);
  no_depth.depth = nullptr;
  EXPECT_THROW(integrator.Integrate(no_depth, &map), CheckError);
  EXPECT_THROW(TsdfMap(0.0), CheckError);
  EXPECT_THROW(TsdfMap(-0.1), CheckError);
  EXPECT_THROW(TsdfMap(std::nan("")), CheckError);
  // Bad user input stays a Status.
  IntegratorOptions bad;
  bad.max_weight = 0.0f;
  TsdfIntegrator bad_integrator(bad);
  EXPECT_FALSE(bad_integrator.Integrate(InputOf(f), &map).ok());
}

// A frame that could reach grid indices beyond the 21-bit keys, or with a non-finite pose, is
// refused before any block is allocated, for every integrator.
TEST(IntegratorInterface, FramesBeyondTheKeyRangeAreInvalidArguments) {
  const Scene scene;
  const RenderedFrame f = Render(scene, ViewPoses()[0]);
  for (IntegratorType type :
       {IntegratorType::kSimple, IntegratorType::kMerged, IntegratorType::kFast, IntegratorType::kProjective}) {
    IntegratorOptions o;
    o.type = type;
    TsdfIntegrator integrator(o);
    TsdfMap tiny(1e-9);
    auto r = integrator.Integrate(InputOf(f), &tiny);
    ASSERT_FALSE(r.ok()) << IntegratorTypeName(type);
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(r.status().message().find("21-bit key range"), std::string::npos) << r.status().message();
    EXPECT_TRUE(tiny.empty());
    // 21 km from the origin at 1 cm.
    TsdfMap cm(0.01);
    FrameInput far = InputOf(f);
    far.world_from_cam.translation.x() += 21000.0;
    EXPECT_EQ(integrator.Integrate(far, &cm).status().code(), StatusCode::kInvalidArgument);
    EXPECT_TRUE(cm.empty());
    FrameInput nan_pose = InputOf(f);
    nan_pose.world_from_cam.translation.y() = std::nan("");
    EXPECT_EQ(integrator.Integrate(nan_pose, &cm).status().code(), StatusCode::kInvalidArgument);
    // Inside the range (+-52 km at 5 cm) the same frame fuses.
    TsdfMap five(0.05);
    EXPECT_TRUE(integrator.Integrate(far, &five).ok());
    EXPECT_FALSE(five.empty());
  }
}

// One frame of the wall x = 2.5 seen head-on from 1.5 m: every pixel measures depth 1.5, so
// inverse-square weighting scales every voxel weight of every integrator by exactly 1 / 1.5^2
// against constant weighting (the drop-off and the ray choice do not depend on the base weight).
TEST(IntegratorInterface, EveryIntegratorUsesTheBaseWeight) {
  const Scene scene;
  const RenderedFrame f = Render(scene, LookAt(Eigen::Vector3d(1.0, 0.0, 1.0), Eigen::Vector3d(2.5, 0.0, 1.0)));
  for (float d : f.depth.buffer()) ASSERT_NEAR(d, 1.5f, 1e-5f);
  for (IntegratorType type : kAllTypes) {
    TsdfMap maps[2] = {TsdfMap(0.04), TsdfMap(0.04)};
    for (int k = 0; k < 2; ++k) {
      IntegratorOptions o;
      o.type = type;
      o.truncation_voxels = 4.0;
      o.num_threads = 1;  // ray casters: the same summation order in both runs
      o.weighting = k == 0 ? WeightingMode::kConstant : WeightingMode::kInverseSquareDepth;
      TsdfIntegrator integrator(o);
      ASSERT_TRUE(integrator.Integrate(InputOf(f), &maps[k]).ok());
    }
    ASSERT_EQ(maps[0].num_blocks(), maps[1].num_blocks()) << IntegratorTypeName(type);
    // Merged rays start at the weighted mean of their points, summed in float: the two runs' means
    // differ by float rounding, which can move a ray's walk across a voxel face (the ray then
    // updates a neighbouring voxel). Its total weight still scales by 1 / 1.5^2.
    const bool per_voxel = type != IntegratorType::kMerged;
    size_t checked = 0;
    double total[2] = {0.0, 0.0};
    maps[0].ForEachBlock([&](const Block& b) {
      const Block* other = maps[1].FindBlock(b.index);
      ASSERT_NE(other, nullptr);
      for (int i = 0; i < kVoxelsPerBlock; ++i) {
        const TsdfVoxel& v = b.voxels[i];
        total[0] += v.weight;
        total[1] += other->voxels[i].weight;
        if (v.weight <= 0.0f || !per_voxel) continue;
        ++checked;
        EXPECT_NEAR(other->voxels[i].weight, v.weight / 2.25f, 2e-5f * v.weight) << IntegratorTypeName(type);
        EXPECT_NEAR(other->voxels[i].distance, v.distance, 1e-5f) << IntegratorTypeName(type);
      }
    });
    EXPECT_GT(total[0], 1000.0) << IntegratorTypeName(type);
    EXPECT_NEAR(total[1], total[0] / 2.25, 2e-3 * total[0]) << IntegratorTypeName(type);
    if (per_voxel) {
      EXPECT_GT(checked, 1000u) << IntegratorTypeName(type);
    }
  }
}

// The projective integrator fuses one measurement per voxel and frame: after one frame each voxel's
// weight is TsdfWeighting's weight of that measurement, drop-off behind the wall included.
TEST(IntegratorInterface, ProjectiveVoxelWeightsAreTheWeightingFunction) {
  const Scene scene;
  const RenderedFrame f = Render(scene, LookAt(Eigen::Vector3d(1.0, 0.0, 1.0), Eigen::Vector3d(2.5, 0.0, 1.0)));
  for (bool simd : {false, true}) {
    IntegratorOptions o;
    o.type = IntegratorType::kProjective;
    o.truncation_voxels = 4.0;
    o.weighting = WeightingMode::kInverseSquareDepth;
    o.use_simd = simd;
    TsdfIntegrator integrator(o);
    TsdfMap map(0.04);
    ASSERT_TRUE(integrator.Integrate(InputOf(f), &map).ok());
    const float trunc = 0.16f;
    const TsdfWeighting weighting(WeightingMode::kInverseSquareDepth, true, 0.04f, trunc);
    size_t behind = 0, front = 0;
    map.ForEachBlock([&](const Block& b) {
      for (const TsdfVoxel& v : b.voxels) {
        if (v.weight <= 0.0f || v.distance >= trunc) continue;
        EXPECT_NEAR(v.weight, weighting.Weight(1.5f, v.distance), 1e-5f) << v.distance;
        if (v.distance < -0.06f) {
          ++behind;
          EXPECT_LT(v.weight, weighting.BaseWeight(1.5f));
        } else {
          ++front;
        }
      }
    });
    EXPECT_GT(behind, 500u);
    EXPECT_GT(front, 500u);
  }
}

}  // namespace
}  // namespace semslam::mapping
