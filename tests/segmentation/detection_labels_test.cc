// Detections -> per-pixel labels (segment with a detection model writes them as labels/ and
// confidence/): constructed detections over a constructed depth image, no network.
#include <gtest/gtest.h>

#include "semslam/core/label_set.h"
#include "semslam/segmentation/indoor_merge.h"

namespace semslam::segmentation {
namespace {

constexpr int kW = 64, kH = 48;

// A wall at 3 m with a "chair" at 1.5 m in x 20..35, y 15..39.
DepthImage ChairDepth() {
  DepthImage depth(kW, kH, 1, 3.0f);
  for (int y = 15; y < 40; ++y)
    for (int x = 20; x < 36; ++x) depth.at(x, y) = 1.5f;
  return depth;
}

Detection Box(float x0, float y0, float x1, float y1, int class_id, float score) {
  Detection d;
  d.x0 = x0;
  d.y0 = y0;
  d.x1 = x1;
  d.y1 = y1;
  d.class_id = class_id;
  d.score = score;
  return d;
}

// Model classes: 0 person, 1 chair, 2 laptop (mapped like configs/label_maps/coco_to_indoor.yaml).
const std::vector<uint16_t> kIndoorMap = {indoor::kPerson, indoor::kChair, indoor::kTvMonitor};

TEST(DetectionLabels, InstanceMaskPixelsTakeTheMappedClassAndTheScore) {
  // The box is larger than the chair: only its depth-consistent pixels are the chair's.
  const std::vector<Detection> dets = {Box(16, 10, 40, 44, 1, 0.8f)};
  auto inst = InstanceMasksFromDepth(ChairDepth(), kW, kH, dets);
  ASSERT_TRUE(inst.ok()) << inst.status().ToString();
  auto out = RasterizeDetections(dets, kIndoorMap, *inst, kW, kH, LabelImage(), MergeOptions());
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  ASSERT_EQ(out->labels.width(), kW);
  ASSERT_EQ(out->labels.height(), kH);
  EXPECT_EQ(out->labels.at(25, 20), indoor::kChair);
  EXPECT_FLOAT_EQ(out->confidence.at(25, 20), 0.8f);
  EXPECT_EQ(out->labels.at(17, 12), indoor::kUnknown);  // in the box, at the wall's depth
  EXPECT_FLOAT_EQ(out->confidence.at(17, 12), 0.0f);
  EXPECT_EQ(out->labels.at(2, 2), indoor::kUnknown);  // outside every box
  size_t chair = 0;
  for (size_t i = 0; i < out->labels.num_pixels(); ++i) chair += out->labels.data()[i] == indoor::kChair;
  EXPECT_EQ(chair, 16u * 25u);
}

TEST(DetectionLabels, StructureFillsTheRestAndWinsOverWeakDetections) {
  const std::vector<Detection> dets = {Box(16, 10, 40, 44, 1, 0.8f), Box(45, 5, 60, 20, 0, 0.3f)};
  DepthImage depth = ChairDepth();
  for (int y = 5; y < 20; ++y)
    for (int x = 45; x < 60; ++x) depth.at(x, y) = 2.0f;  // the weak "person"
  auto inst = InstanceMasksFromDepth(depth, kW, kH, dets);
  ASSERT_TRUE(inst.ok());
  LabelImage structure(kW / 2, kH / 2, 1, indoor::kWall);  // other size: resampled nearest
  for (int x = 0; x < kW / 2; ++x) structure.at(x, kH / 2 - 1) = indoor::kFloor;
  MergeOptions merge;
  merge.structure_confidence = 0.7f;
  auto out = RasterizeDetections(dets, kIndoorMap, *inst, kW, kH, structure, merge);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_EQ(out->labels.at(25, 20), indoor::kChair);  // 0.8 >= min_object_confidence 0.5
  EXPECT_FLOAT_EQ(out->confidence.at(25, 20), 0.8f);
  EXPECT_EQ(out->labels.at(50, 10), indoor::kWall);  // person at 0.3 yields to the structure class
  EXPECT_FLOAT_EQ(out->confidence.at(50, 10), 0.7f);
  EXPECT_EQ(out->labels.at(2, 2), indoor::kWall);
  EXPECT_EQ(out->labels.at(2, kH - 1), indoor::kFloor);
  // Without structure the weak detection keeps its class.
  auto bare = RasterizeDetections(dets, kIndoorMap, *inst, kW, kH, LabelImage(), merge);
  ASSERT_TRUE(bare.ok());
  EXPECT_EQ(bare->labels.at(50, 10), indoor::kPerson);
  EXPECT_FLOAT_EQ(bare->confidence.at(50, 10), 0.3f);
}

TEST(DetectionLabels, WithoutDepthWholeBoxesAndTheHigherScoreWins) {
  const std::vector<Detection> dets = {Box(0, 0, 20, 20, 2, 0.9f), Box(10, 10, 30, 30, 0, 0.6f)};
  auto out = RasterizeDetections(dets, kIndoorMap, LabelImage(), kW, kH, LabelImage(), MergeOptions());
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_EQ(out->labels.at(5, 5), indoor::kTvMonitor);
  EXPECT_EQ(out->labels.at(15, 15), indoor::kTvMonitor);  // overlap: 0.9 over 0.6
  EXPECT_EQ(out->labels.at(25, 25), indoor::kPerson);
  EXPECT_FLOAT_EQ(out->confidence.at(25, 25), 0.6f);
  EXPECT_EQ(out->labels.at(35, 35), indoor::kUnknown);
}

TEST(DetectionLabels, BadInputsAreErrors) {
  const std::vector<Detection> dets = {Box(0, 0, 20, 20, 7, 0.9f)};
  EXPECT_FALSE(RasterizeDetections(dets, kIndoorMap, LabelImage(), kW, kH, LabelImage(), MergeOptions()).ok());
  EXPECT_FALSE(RasterizeDetections({}, {}, LabelImage(), kW, kH, LabelImage(), MergeOptions()).ok());
  LabelImage inst(kW, kH, 1, 0);
  inst.at(3, 3) = 2;  // instance 2 of one detection
  EXPECT_FALSE(
      RasterizeDetections({Box(0, 0, 5, 5, 1, 0.9f)}, kIndoorMap, inst, kW, kH, LabelImage(), MergeOptions()).ok());
}

TEST(DetectionLabels, OverlayDrawsAThickBoxAndANameTag) {
  const int W = 320, H = 240;
  ColorImage rgb(W, H, 3, 128);
  const std::vector<Detection> dets = {Box(100, 80, 200, 200, 1, 0.87f)};
  LabelSet colours;
  ASSERT_TRUE(colours.Add(LabelInfo{0, "person", {255, 0, 0}}).ok());
  ASSERT_TRUE(colours.Add(LabelInfo{1, "chair", {0, 0, 255}}).ok());
  const ColorImage ov = DetectionOverlay(rgb, LabelImage(), IndoorLabelSet(), dets, {"person", "chair"}, colours);
  ASSERT_EQ(ov.width(), W);
  // The outline is 2 px wide in the class colour (not a 1-px line).
  int outline = 0;
  for (int y = 195; y < 206; ++y) outline += ov.at(150, y, 2) == 255 && ov.at(150, y, 0) == 0;
  EXPECT_GE(outline, 2);
  // A filled tag above the box carries the text: class colour and ink pixels in the tag rows.
  size_t tag = 0, ink = 0;
  for (int y = 62; y < 80; ++y)
    for (int x = 100; x < 160; ++x) {
      const bool blue = ov.at(x, y, 0) == 0 && ov.at(x, y, 2) == 255;
      tag += blue;
      ink += !blue && ov.at(x, y, 0) != 128;
    }
  EXPECT_GT(tag, 300u);
  EXPECT_GT(ink, 20u);
  EXPECT_EQ(ov.at(10, 10, 0), 128);  // untouched elsewhere
}

}  // namespace
}  // namespace semslam::segmentation
