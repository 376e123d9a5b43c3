#include "semslam/mvs/view_selection.h"

#include <gtest/gtest.h>

#include <cstdlib>

#include "mvs_test_scene.h"
#include "semslam/mvs/search_domain.h"

namespace semslam::mvs {
namespace {

std::vector<Rigid3d> Poses(const mvs_test::TerrainViews& v) {
  std::vector<Rigid3d> poses;
  for (const MvsImage& im : v.images) poses.push_back(im.world_from_cam);
  return poses;
}

TEST(ViewSelection, PicksViewsInTheDocumentedBaselineAndAngleRange) {
  const mvs_test::TerrainViews& v = mvs_test::SmallTerrainSurvey();
  const std::vector<Rigid3d> poses = Poses(v);
  const std::vector<Eigen::Vector3d> sparse = PointsFromDepth(v.depth[7], v.setup.camera, poses[7], 10);
  const std::vector<Eigen::Vector3d> scene = ReferenceScenePoints(v.setup.camera, poses[7], sparse, 0.0);
  ASSERT_GE(scene.size(), sparse.size() * 8 / 10);  // points on the image border may fall just outside
  const ViewSelectionOptions o;
  const std::vector<ViewCandidate> views = SelectSourceViews(7, poses, v.setup.camera, scene, o);
  ASSERT_FALSE(views.empty());
  EXPECT_LE(views.size(), static_cast<size_t>(o.max_views));
  for (size_t i = 0; i < views.size(); ++i) {
    EXPECT_NE(views[i].index, 7u);
    EXPECT_GE(views[i].baseline_ratio, o.min_baseline_ratio);
    EXPECT_LE(views[i].baseline_ratio, o.max_baseline_ratio);
    EXPECT_GE(views[i].angle_deg, o.min_angle_deg);
    EXPECT_LE(views[i].angle_deg, o.max_angle_deg);
    EXPECT_GE(views[i].overlap, o.min_overlap);
    if (i > 0) {
      EXPECT_GE(views[i].cost, views[i - 1].cost);
    }
  }
  // Frames are 6 m apart at ~60 m: rho* = 0.2 is about 2 frames away.
  EXPECT_EQ(std::abs(static_cast<int>(views[0].index) - 7), 2);
  // A larger target moves the choice outwards: the selection follows the geometry, not a count.
  ViewSelectionOptions far = o;
  far.target_baseline_ratio = 0.4;
  far.target_angle_deg = 22.0;
  const std::vector<ViewCandidate> far_views = SelectSourceViews(7, poses, v.setup.camera, scene, far);
  ASSERT_FALSE(far_views.empty());
  EXPECT_GE(std::abs(static_cast<int>(far_views[0].index) - 7), 3);
  // A view without overlap (or the reference itself) is never picked: narrow the ratio range.
  ViewSelectionOptions none = o;
  none.min_baseline_ratio = 0.01;
  none.target_baseline_ratio = 0.02;
  none.max_baseline_ratio = 0.03;
  EXPECT_TRUE(SelectSourceViews(7, poses, v.setup.camera, scene, none).empty());
}

TEST(ViewSelection, WithoutSparsePointsUsesTheDomainDepth) {
  const mvs_test::TerrainViews& v = mvs_test::SmallTerrainSurvey();
  const std::vector<Rigid3d> poses = Poses(v);
  const std::vector<Eigen::Vector3d> grid = ReferenceScenePoints(v.setup.camera, poses[7], {}, 60.0);
  EXPECT_EQ(grid.size(), 25u);
  const ViewCandidate c = ScoreSourceView(v.setup.camera, poses[7], poses[9], grid);
  EXPECT_NEAR(c.baseline_m, 12.0, 0.5);
  EXPECT_NEAR(c.baseline_ratio, c.baseline_m / 60.0, 0.02);
  EXPECT_GT(c.angle_deg, 8.0);
  EXPECT_LT(c.angle_deg, 14.0);
  EXPECT_TRUE(ViewSelectionOptions{}.Check().ok());
  ViewSelectionOptions bad;
  bad.min_baseline_ratio = 0.5;
  EXPECT_FALSE(bad.Check().ok());
}

TEST(ViewSelection, KeyframesFollowTheBaselineRatio) {
  const mvs_test::TerrainViews& v = mvs_test::SmallTerrainSurvey();
  const std::vector<Rigid3d> poses = Poses(v);
  const std::vector<size_t> every = SelectKeyframes(poses, 60.0, 0.09, 0.0);
  EXPECT_EQ(every.size(), poses.size());
  const std::vector<size_t> half = SelectKeyframes(poses, 60.0, 0.19, 0.0);
  ASSERT_GE(half.size(), 2u);
  EXPECT_EQ(half[0], 0u);
  EXPECT_EQ(half[1], 2u);
  EXPECT_LE(half.size(), poses.size() / 2 + 1);
}

}  // namespace
}  // namespace semslam::mvs
