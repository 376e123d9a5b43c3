// Object metrics on constructed cases whose answers are computed by hand (object_metrics.h).
#include "semslam/eval/object_metrics.h"

#include <cmath>
#include <variant>

#include <gtest/gtest.h>

namespace semslam::eval {
namespace {

io::MapObjectRecord Obj(const std::string& cls, double x, double score = 1.0, double yaw = 0,
                        Eigen::Vector3d size = Eigen::Vector3d::Ones()) {
  io::MapObjectRecord r;
  r.class_name = cls;
  r.score = score;
  r.box.center = Eigen::Vector3d(x, 0, 0.5);
  r.box.size = size;
  r.box.yaw = yaw;
  return r;
}

io::TrackedBox Tb(double stamp, int64_t id, double x, const std::string& cls = "chair",
                  Eigen::Vector3d size = Eigen::Vector3d::Ones()) {
  io::TrackedBox b;
  b.stamp_s = stamp;
  b.track_id = id;
  b.class_name = cls;
  b.box.center = Eigen::Vector3d(x, 0, 0.5);
  b.box.size = size;
  return b;
}

TEST(ObjectDetection, PerfectDetectorHasApOneAndZeroErrors) {
  const std::vector<io::MapObjectRecord> gt{Obj("chair", 0), Obj("chair", 3), Obj("table", 6, 1, 0.4,
                                                                                   Eigen::Vector3d(2, 1, 0.8))};
  auto r = EvaluateObjectDetection(gt, gt);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ(r->classes.size(), 2u);
  EXPECT_EQ(r->classes_with_gt, 2);
  for (size_t t = 0; t < 2; ++t) {
    EXPECT_DOUBLE_EQ(r->map[t], 1.0);
    EXPECT_DOUBLE_EQ(r->mar[t], 1.0);
  }
  EXPECT_EQ(r->matched, 3);
  EXPECT_EQ(r->matched_elongated, 1);  // the 2 x 1 table
  EXPECT_DOUBLE_EQ(r->mean_center_error_m, 0.0);
  EXPECT_DOUBLE_EQ(r->mean_yaw_error_deg, 0.0);
}

TEST(ObjectDetection, DuplicateIsAFalsePositive) {
  // Two identical detections of one GT box: TP then FP; precision 1 then 1/2, AP stays 1.
  const std::vector<io::MapObjectRecord> gt{Obj("chair", 0)};
  auto r = EvaluateObjectDetection({Obj("chair", 0, 0.9), Obj("chair", 0, 0.8)}, gt);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->classes[0].true_positives[0], 1);
  EXPECT_DOUBLE_EQ(r->classes[0].ap[0], 1.0);
  // A false positive ranked first: recall [0, 1], precision [0, 1/2] -> AP 1/2.
  r = EvaluateObjectDetection({Obj("chair", 10, 0.9), Obj("chair", 0, 0.8)}, gt);
  ASSERT_TRUE(r.ok());
  EXPECT_DOUBLE_EQ(r->classes[0].ap[0], 0.5);
  EXPECT_DOUBLE_EQ(r->classes[0].ar[0], 1.0);
}

TEST(ObjectDetection, PerObjectRowsNameTruePositivesMissedBoxesAndFalsePositives) {
  // GT chairs 1 (x 0) and 2 (x 3); detections 10 (x 0.5: IoU 1/3, a TP at 0.25) and 11 (x 10: FP),
  // with the error IoU at 0.5 the first is a miss (its best detection 10 with IoU 1/3) and both are FPs.
  std::vector<io::MapObjectRecord> gt{Obj("chair", 0), Obj("chair", 3)}, est{Obj("chair", 0.5, 0.9),
                                                                            Obj("chair", 10, 0.8)};
  gt[0].id = 1, gt[1].id = 2, est[0].id = 10, est[1].id = 11;
  est[0].box.size.z() = 0.8;  // bottom at 0.1, top at 0.9: 0.1 and -0.1 against the GT's 0 and 1
  est[0].box.center.z() = 0.5;
  auto r = EvaluateObjectDetection(est, gt);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->matches.size(), 3u);
  EXPECT_EQ(r->matches[0].kind, "tp");
  EXPECT_EQ(r->matches[0].gt_id, 1);
  EXPECT_EQ(r->matches[0].est_id, 10);
  EXPECT_NEAR(r->matches[0].iou, 0.4 / (1 + 0.8 - 0.4), 1e-12);
  EXPECT_EQ(r->matches[1].kind, "missed");
  EXPECT_EQ(r->matches[1].gt_id, 2);
  EXPECT_EQ(r->matches[1].est_id, -1);  // no detection overlaps it
  EXPECT_EQ(r->matches[2].kind, "fp");
  EXPECT_EQ(r->matches[2].est_id, 11);
  EXPECT_EQ(r->matches[2].gt_id, -1);
  const io::ResultTable table = ObjectMatchTable(*r);
  ASSERT_EQ(table.rows().size(), 3u);
  EXPECT_NEAR(std::get<double>(table.rows()[0][5]), 0.5, 1e-12);   // centre error
  EXPECT_NEAR(std::get<double>(table.rows()[0][7]), 0.1, 1e-12);   // bottom
  EXPECT_NEAR(std::get<double>(table.rows()[0][8]), -0.1, 1e-12);  // top
  EXPECT_TRUE(std::holds_alternative<std::monostate>(table.rows()[1][5]));
  ObjectDetectionOptions o;
  o.error_iou = 0.5;
  r = EvaluateObjectDetection(est, gt, o);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->matches.size(), 4u);
  EXPECT_EQ(r->matches[0].kind, "missed");
  EXPECT_EQ(r->matches[0].est_id, 10);
  EXPECT_EQ(r->matches[2].kind, "fp");
  EXPECT_EQ(r->matches[2].gt_id, 1);
  EXPECT_EQ(r->matches[3].kind, "fp");
}

TEST(ObjectDetection, AllPointsInterpolation) {
  // TP, FP, TP of 2 GT: recall .5 .5 1, precision 1 .5 2/3 -> AP = .5 * 1 + .5 * 2/3.
  const std::vector<io::MapObjectRecord> gt{Obj("chair", 0), Obj("chair", 3)};
  auto r = EvaluateObjectDetection({Obj("chair", 0, 0.9), Obj("chair", 10, 0.8), Obj("chair", 3, 0.7)}, gt);
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->classes[0].ap[0], 0.5 + 0.5 * 2.0 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(AllPointsAveragePrecision({0.5, 0.5, 1.0}, {1.0, 0.5, 2.0 / 3.0}), 0.5 + 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(AllPointsAveragePrecision({}, {}), 0.0);
}

TEST(ObjectDetection, IouThresholdsAndCentreError) {
  // A unit cube shifted by 0.5 m: IoU 0.5 / 1.5 = 1/3, a TP at 0.25 only.
  auto r = EvaluateObjectDetection({Obj("chair", 0.5)}, {Obj("chair", 0)});
  ASSERT_TRUE(r.ok());
  EXPECT_DOUBLE_EQ(r->classes[0].ap[0], 1.0);
  EXPECT_DOUBLE_EQ(r->classes[0].ap[1], 0.0);
  EXPECT_DOUBLE_EQ(r->map[1], 0.0);
  EXPECT_EQ(r->matched, 1);
  EXPECT_NEAR(r->mean_center_error_m, 0.5, 1e-12);
}

TEST(ObjectDetection, YawErrorIsModuloHalfTurn) {
  const Eigen::Vector3d long_box(2, 1, 1);
  auto r = EvaluateObjectDetection({Obj("sofa", 0, 1, 0.1 + M_PI, long_box)}, {Obj("sofa", 0, 1, 0, long_box)});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->matched_elongated, 1);
  EXPECT_NEAR(r->mean_yaw_error_deg, 0.1 * 180 / M_PI, 1e-9);
  EXPECT_NEAR(r->mean_yaw_error_elongated_deg, 0.1 * 180 / M_PI, 1e-9);
}

TEST(ObjectDetection, ClassesWithoutGtAndWrongClasses) {
  const std::vector<io::MapObjectRecord> gt{Obj("chair", 0)};
  // A table where the chair is: no chair TP; "table" is not a GT class and is not evaluated.
  auto r = EvaluateObjectDetection({Obj("table", 0), Obj("lamp", 5)}, gt);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->classes.size(), 1u);
  EXPECT_DOUBLE_EQ(r->map[0], 0.0);
  ObjectDetectionOptions o;
  o.classes = {"chair", "lamp"};
  r = EvaluateObjectDetection({Obj("chair", 0), Obj("lamp", 5)}, gt, o);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->classes.size(), 2u);
  EXPECT_EQ(r->classes_with_gt, 1);  // lamp has detections but no GT: no term in the mean
  EXPECT_DOUBLE_EQ(r->map[0], 1.0);
}

TEST(ObjectDetection, RejectsBadInput) {
  ObjectDetectionOptions o;
  o.iou_thresholds = {1.5};
  EXPECT_FALSE(EvaluateObjectDetection({}, {}, o).ok());
  io::MapObjectRecord bad = Obj("chair", 0);
  bad.box.size.x() = -1;
  EXPECT_FALSE(EvaluateObjectDetection({bad}, {Obj("chair", 0)}).ok());
}

TEST(Tracking, PerfectTracksScoreOne) {
  std::vector<io::TrackedBox> gt, est;
  for (int f = 0; f < 5; ++f)
    for (int k = 0; k < 2; ++k) {
      gt.push_back(Tb(0.1 * f, k + 1, 3.0 * k));
      est.push_back(Tb(0.1 * f, 10 + k, 3.0 * k));
    }
  auto r = EvaluateTracking(est, gt);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->frames, 5);
  EXPECT_EQ(r->matches, 10);
  EXPECT_DOUBLE_EQ(r->mota, 1.0);
  EXPECT_DOUBLE_EQ(r->motp_iou, 1.0);
  EXPECT_EQ(r->id_switches, 0);
  EXPECT_EQ(r->fragmentations, 0);
  EXPECT_DOUBLE_EQ(r->idf1, 1.0);
  EXPECT_EQ(r->jitter_objects, 2);
  EXPECT_DOUBLE_EQ(r->jitter_center_m, 0.0);
}

TEST(Tracking, SwappedIdIsOneSwitchAndHalvesIdf1) {
  std::vector<io::TrackedBox> gt, est;
  for (int f = 0; f < 4; ++f) {
    gt.push_back(Tb(f, 1, 0));
    est.push_back(Tb(f, f < 2 ? 7 : 8, 0));
  }
  auto r = EvaluateTracking(est, gt);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->id_switches, 1);
  EXPECT_DOUBLE_EQ(r->mota, 0.75);
  EXPECT_EQ(r->idtp, 2);
  EXPECT_EQ(r->idfn, 2);
  EXPECT_EQ(r->idfp, 2);
  EXPECT_DOUBLE_EQ(r->idf1, 0.5);
}

TEST(Tracking, MissFragmentsAndFalsePositive) {
  std::vector<io::TrackedBox> gt, est;
  for (int f = 0; f < 4; ++f) {
    gt.push_back(Tb(f, 1, 0));
    if (f != 2) est.push_back(Tb(f, 5, 0));
  }
  est.push_back(Tb(1, 6, 20));  // nothing there
  auto r = EvaluateTracking(est, gt);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->false_negatives, 1);
  EXPECT_EQ(r->false_positives, 1);
  EXPECT_EQ(r->fragmentations, 1);
  EXPECT_EQ(r->id_switches, 0);
  EXPECT_DOUBLE_EQ(r->mota, 0.5);  // 1 - (1 + 1 + 0) / 4
  EXPECT_EQ(r->idtp, 3);
  EXPECT_DOUBLE_EQ(r->idf1, 6.0 / 8.0);  // 2 * 3 / (4 GT + 4 estimated)
}

TEST(Tracking, HungarianBeatsGreedy) {
  // P overlaps B best (0.626) but A too (0.575); Q overlaps only B (0.538). Greedy P-B leaves A
  // and Q unmatched; the assignment matches both.
  const std::vector<io::TrackedBox> gt{Tb(0, 1, 0), Tb(0, 2, 0.5)};
  const std::vector<io::TrackedBox> est{Tb(0, 10, 0.27), Tb(0, 11, 0.8)};
  auto r = EvaluateTracking(est, gt);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->matches, 2);
  EXPECT_EQ(r->false_negatives, 0);
  EXPECT_NEAR(r->motp_iou, 0.5 * (0.73 / 1.27 + 0.7 / 1.3), 1e-12);
}

TEST(Tracking, StampToleranceAndClasses) {
  TrackingOptions o;
  o.max_time_diff_s = 0.02;
  auto r = EvaluateTracking({Tb(1.01, 3, 0), Tb(1.5, 3, 0)}, {Tb(1.0, 1, 0)}, o);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->matches, 1);
  EXPECT_EQ(r->est_boxes_unmatched_stamp, 1);
  EXPECT_EQ(r->est_boxes, 1);
  r = EvaluateTracking({Tb(1.0, 3, 0, "table")}, {Tb(1.0, 1, 0)}, o);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->matches, 0);
  EXPECT_EQ(r->false_positives, 1);
  o.class_aware = false;
  r = EvaluateTracking({Tb(1.0, 3, 0, "table")}, {Tb(1.0, 1, 0)}, o);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->matches, 1);
}

TEST(Tracking, JitterOfStaticObjects) {
  // Centre +-1 cm in x, size 1.00 / 1.02 in x: both spreads are 1 cm.
  std::vector<io::TrackedBox> gt, est;
  for (int f = 0; f < 4; ++f) {
    gt.push_back(Tb(f, 1, 0));
    est.push_back(Tb(f, 2, f % 2 ? 0.01 : -0.01, "chair", Eigen::Vector3d(f % 2 ? 1.02 : 1.0, 1, 1)));
  }
  // A moving GT object (1 m per frame) is not static: no jitter term.
  for (int f = 0; f < 4; ++f) {
    gt.push_back(Tb(f, 9, 10.0 + f));
    est.push_back(Tb(f, 19, 10.0 + f));
  }
  auto r = EvaluateTracking(est, gt);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->jitter_objects, 1);
  EXPECT_NEAR(r->jitter_center_m, 0.01, 1e-12);
  EXPECT_NEAR(r->jitter_size_m, 0.01, 1e-12);
}

TEST(Tracking, RejectsDuplicateIdsInAFrame) {
  auto r = EvaluateTracking({Tb(0, 3, 0), Tb(0, 3, 5)}, {Tb(0, 1, 0)});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("twice"), std::string::npos);
}

}  // namespace
}  // namespace semslam::eval
