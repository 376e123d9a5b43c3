// Real models from ../shared/models on real photos: ESPNetv2 labels the sofa, YOLOX-nano finds
// the dog, every decoder agrees with a plain-loop reference decoding of the raw output tensors,
// and bad inputs (unloadable model, output shape that does not fit, missing class file) give
// errors that name the file.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>

#include <gtest/gtest.h>

#include "semslam/io/image_io.h"
#include "semslam/segmentation/model.h"
#include "test_paths.h"

namespace semslam::segmentation {
namespace {

namespace fs = std::filesystem;
using semslam::testing::ScratchDir;
using semslam::testing::SharedModelsDir;
using semslam::testing::SourceDir;

fs::path ConfigPath(const std::string& name) { return SourceDir() / "configs" / "models" / name; }
fs::path TestImage(const std::string& name) { return SharedModelsDir() / "test_images" / name; }

std::unique_ptr<Model> Load(const std::string& config_name, bool fast_path = true) {
  auto config = LoadModelConfig(ConfigPath(config_name), SharedModelsDir());
  EXPECT_TRUE(config.ok()) << config.status().ToString();
  if (!config.ok()) return nullptr;
  BackendOptions options;
  options.threads = 2;
  options.fast_path = fast_path;
  auto model = CreateModel(*config, options);
  EXPECT_TRUE(model.ok()) << model.status().ToString();
  return model.ok() ? std::move(*model) : nullptr;
}

ColorImage LoadImage(const std::string& name) {
  auto image = io::ReadColorImage(TestImage(name));
  EXPECT_TRUE(image.ok()) << image.status().ToString();
  return image.ok() ? *image : ColorImage();
}

// ---- Reference decodings: plain loops over the raw tensors, written from the model READMEs. ----

struct RefBox {
  double x0, y0, x1, y1, score;
  int cls;
};

double RefIoU(const RefBox& a, const RefBox& b) {
  const double iw = std::min(a.x1, b.x1) - std::max(a.x0, b.x0), ih = std::min(a.y1, b.y1) - std::max(a.y0, b.y0);
  if (iw <= 0 || ih <= 0) return 0;
  const double inter = iw * ih;
  return inter / ((a.x1 - a.x0) * (a.y1 - a.y0) + (b.x1 - b.x0) * (b.y1 - b.y0) - inter);
}

std::vector<RefBox> RefNms(std::vector<RefBox> boxes, double thr) {
  std::vector<RefBox> kept;
  while (!boxes.empty()) {
    size_t best = 0;
    for (size_t i = 1; i < boxes.size(); ++i)
      if (boxes[i].score > boxes[best].score) best = i;
    const RefBox b = boxes[best];
    kept.push_back(b);
    std::vector<RefBox> rest;
    for (size_t i = 0; i < boxes.size(); ++i)
      if (i != best && !(boxes[i].cls == b.cls && RefIoU(boxes[i], b) > thr)) rest.push_back(boxes[i]);
    boxes.swap(rest);
  }
  return kept;
}

RefBox Clip(RefBox b, int w, int h) {
  b.x0 = std::clamp(b.x0, 0.0, double(w));
  b.x1 = std::clamp(b.x1, 0.0, double(w));
  b.y0 = std::clamp(b.y0, 0.0, double(h));
  b.y1 = std::clamp(b.y1, 0.0, double(h));
  return b;
}

void ExpectSameBoxes(const std::vector<RefBox>& ref, const std::vector<Detection>& ours) {
  ASSERT_EQ(ref.size(), ours.size());
  for (const RefBox& r : ref) {
    bool found = false;
    for (const Detection& d : ours)
      if (d.class_id == r.cls && std::abs(d.score - r.score) < 1e-5 && std::abs(d.x0 - r.x0) < 1e-2 &&
          std::abs(d.y0 - r.y0) < 1e-2 && std::abs(d.x1 - r.x1) < 1e-2 && std::abs(d.y1 - r.y1) < 1e-2)
        found = true;
    EXPECT_TRUE(found) << "reference box class " << r.cls << " score " << r.score << " [" << r.x0 << "," << r.y0
                       << "," << r.x1 << "," << r.y1 << "] not decoded";
  }
}

std::string ClassName(const Model& m, int id) { return m.config().class_names.at(id); }

TEST(EspnetRealdata, LabelsTheSofaAndMatchesReferenceDecoding) {
  SEMSLAM_REQUIRE_PATH(TestImage("indoor_nyu_sample.png"));
  SEMSLAM_REQUIRE_PATH(SharedModelsDir() / "espnetv2_voc" / "espnetv2_s2.0_pascal_384.onnx");
  auto model = Load("espnetv2_voc.yaml");
  ASSERT_NE(model, nullptr);
  const ColorImage image = LoadImage("indoor_nyu_sample.png");
  ASSERT_EQ(image.width(), 512);
  auto seg = model->Segment(image, /*topk=*/3);
  ASSERT_TRUE(seg.ok()) << seg.status().ToString();
  ASSERT_EQ(seg->labels.width(), 512);
  ASSERT_EQ(seg->labels.height(), 424);

  // Sofa box, chosen once by looking at the photo (512x424): the right half of the corner sofa,
  // back cushions and seat, right of the coffee table and below the wall: x in [185, 300),
  // y in [220, 295). The network output on it was checked by eye in the overlay.
  const int sofa = 18;  // VOC "sofa"
  ASSERT_EQ(ClassName(*model, sofa), "sofa");
  size_t in_box = 0, sofa_pixels = 0;
  for (int y = 220; y < 295; ++y)
    for (int x = 185; x < 300; ++x, ++in_box) sofa_pixels += seg->labels.at(x, y) == sofa;
  EXPECT_GT(sofa_pixels, in_box / 2) << sofa_pixels << " of " << in_box;
  std::cout << "sofa box: " << sofa_pixels << " of " << in_box << " pixels labelled sofa\n";
  // The white wall above the sofa is not sofa.
  size_t wall_sofa = 0;
  for (int y = 40; y < 150; ++y)
    for (int x = 320; x < 420; ++x) wall_sofa += seg->labels.at(x, y) == sofa;
  EXPECT_EQ(wall_sofa, 0u);

  // Reference: nearest input pixel of each frame pixel (stretch resize), argmax and softmax
  // over the 21 logits of the raw 1x21x384x384 tensor.
  auto raw = model->Forward(image);
  ASSERT_TRUE(raw.ok()) << raw.status().ToString();
  ASSERT_EQ(raw->tensors.size(), 1u);
  const Tensor& t = raw->tensors[0];
  ASSERT_EQ(t.shape, (std::vector<int>{1, 21, 384, 384}));
  size_t mismatches = 0;
  double max_conf_err = 0, max_topk_err = 0;
  for (int y = 0; y < 424; y += 3)
    for (int x = 0; x < 512; x += 3) {
      const int ix = std::min(383, int(std::floor((x + 0.5) * 384.0 / 512)));
      const int iy = std::min(383, int(std::floor((y + 0.5) * 384.0 / 424)));
      std::vector<double> logit(21);
      for (int c = 0; c < 21; ++c) logit[c] = t.data[(size_t(c) * 384 + iy) * 384 + ix];
      const int best = int(std::max_element(logit.begin(), logit.end()) - logit.begin());
      double sum = 0;
      for (double l : logit) sum += std::exp(l - logit[best]);
      mismatches += seg->labels.at(x, y) != best;
      max_conf_err = std::max(max_conf_err, std::abs(seg->confidence.at(x, y) - 1.0 / sum));
      // second most probable
      std::vector<int> order(21);
      for (int c = 0; c < 21; ++c) order[c] = c;
      // Ties keep the lower class id first, as the decoder (and max_element above) does: std::sort
      // left tied classes in an arbitrary order (pixel 408,258 of this frame has two equal logits).
      std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return logit[a] > logit[b]; });
      EXPECT_EQ(seg->topk_ids.at(x, y, 0), best);
      if (seg->topk_ids.at(x, y, 1) != order[1]) ++mismatches;
      max_topk_err = std::max(max_topk_err, std::abs(seg->topk_probs.at(x, y, 1) - std::exp(logit[order[1]] - logit[best]) / sum));
    }
  EXPECT_EQ(mismatches, 0u);
  EXPECT_LT(max_conf_err, 1e-5);
  EXPECT_LT(max_topk_err, 1e-5);

  // The plain OpenCV preprocessing (blobFromImage) gives the same labels up to float rounding.
  auto plain = Load("espnetv2_voc.yaml", /*fast_path=*/false);
  ASSERT_NE(plain, nullptr);
  auto seg_plain = plain->Segment(image);
  ASSERT_TRUE(seg_plain.ok());
  size_t same = 0;
  for (size_t i = 0; i < seg->labels.num_pixels(); ++i) same += seg->labels.data()[i] == seg_plain->labels.data()[i];
  EXPECT_GT(double(same) / seg->labels.num_pixels(), 0.999);
}

TEST(YoloxRealdata, FindsTheDogAndMatchesReferenceDecoding) {
  SEMSLAM_REQUIRE_PATH(TestImage("dog.jpg"));
  SEMSLAM_REQUIRE_PATH(SharedModelsDir() / "yolox_nano" / "yolox_nano.onnx");
  auto model = Load("yolox_nano.yaml");
  ASSERT_NE(model, nullptr);
  const ColorImage image = LoadImage("dog.jpg");  // 768x576
  auto dets = model->Detect(image);
  ASSERT_TRUE(dets.ok()) << dets.status().ToString();
  for (const Detection& d : *dets)
    std::cout << model->config().name << ": " << ClassName(*model, d.class_id) << " " << d.score << " [" << d.x0
              << ", " << d.y0 << ", " << d.x1 << ", " << d.y1 << "]\n";
  // The dog sits in the lower left of dog.jpg (about x 130-310, y 220-540 of 768x576).
  bool dog = false;
  for (const Detection& d : *dets)
    if (ClassName(*model, d.class_id) == "dog" && d.score > 0.5) {
      dog = true;
      const float cx = (d.x0 + d.x1) / 2, cy = (d.y0 + d.y1) / 2;
      EXPECT_LT(cx, 384);
      EXPECT_GT(cy, 288);
    }
  EXPECT_TRUE(dog);

  auto raw = model->Forward(image);
  ASSERT_TRUE(raw.ok());
  ASSERT_EQ(raw->tensors.size(), 1u);
  const Tensor& t = raw->tensors[0];
  ASSERT_EQ(t.shape, (std::vector<int>{1, 3549, 85}));
  // README: letterbox r = min(416/H, 416/W) at the top-left; rows are strides 8, 16, 32 grids;
  // cx = (o0 + gx) * s, w = exp(o2) * s, score = o4 * cls; boxes / r; NMS 0.45.
  const double r = std::min(416.0 / 576, 416.0 / 768);
  std::vector<RefBox> cand;
  int row = 0;
  for (int s : {8, 16, 32})
    for (int gy = 0; gy < 416 / s; ++gy)
      for (int gx = 0; gx < 416 / s; ++gx, ++row) {
        const float* o = &t.data[size_t(row) * 85];
        int cls = 0;
        for (int c = 0; c < 80; ++c)
          if (o[5 + c] > o[5 + cls]) cls = c;
        const double score = o[4] * o[5 + cls];
        if (score < 0.3) continue;
        const double cx = (o[0] + gx) * s, cy = (o[1] + gy) * s, w = std::exp(o[2]) * s, h = std::exp(o[3]) * s;
        // The model's letterbox keeps the resized size rounded to whole pixels: 416 x 312.
        const double sx = 416.0 / 768, sy = std::round(576 * r) / 576;
        cand.push_back(Clip({(cx - w / 2) / sx, (cy - h / 2) / sy, (cx + w / 2) / sx, (cy + h / 2) / sy, score, cls},
                            768, 576));
      }
  ExpectSameBoxes(RefNms(cand, 0.45), *dets);
}

TEST(YoloFastestRealdata, FindsTheDogAndMatchesReferenceDecoding) {
  SEMSLAM_REQUIRE_PATH(TestImage("dog.jpg"));
  SEMSLAM_REQUIRE_PATH(SharedModelsDir() / "yolo_fastest" / "yolo-fastest-1.1-xl.weights");
  auto model = Load("yolo_fastest.yaml");
  ASSERT_NE(model, nullptr);
  const ColorImage image = LoadImage("dog.jpg");
  auto dets = model->Detect(image);
  ASSERT_TRUE(dets.ok()) << dets.status().ToString();
  for (const Detection& d : *dets)
    std::cout << model->config().name << ": " << ClassName(*model, d.class_id) << " " << d.score << " [" << d.x0
              << ", " << d.y0 << ", " << d.x1 << ", " << d.y1 << "]\n";
  bool dog = false;
  for (const Detection& d : *dets) dog |= ClassName(*model, d.class_id) == "dog" && d.score > 0.5;
  EXPECT_TRUE(dog);
  auto raw = model->Forward(image);
  ASSERT_TRUE(raw.ok());
  ASSERT_EQ(raw->tensors.size(), 2u);
  // README: rows [cx, cy, w, h relative, obj, 80 scores]; score = max class score, thr 0.3,
  // boxes * (W, H) of the original image (plain resize), NMS 0.45.
  std::vector<RefBox> cand;
  for (const Tensor& t : raw->tensors) {
    ASSERT_EQ(t.shape.back(), 85);
    const int rows = int(t.data.size() / 85);
    for (int i = 0; i < rows; ++i) {
      const float* o = &t.data[size_t(i) * 85];
      int cls = 0;
      for (int c = 0; c < 80; ++c)
        if (o[5 + c] > o[5 + cls]) cls = c;
      if (o[5 + cls] < 0.3) continue;
      cand.push_back(Clip({(o[0] - o[2] / 2) * 768, (o[1] - o[3] / 2) * 576, (o[0] + o[2] / 2) * 768,
                           (o[1] + o[3] / 2) * 576, o[5 + cls], cls},
                          768, 576));
    }
  }
  ExpectSameBoxes(RefNms(cand, 0.45), *dets);
}

TEST(NanodetRealdata, MatchesReferenceDecodingWithOutputsPickedByShape) {
  SEMSLAM_REQUIRE_PATH(TestImage("indoor_nyu_sample.png"));
  SEMSLAM_REQUIRE_PATH(SharedModelsDir() / "nanodet_m" / "nanodet-m_320.onnx");
  auto model = Load("nanodet_m.yaml");
  ASSERT_NE(model, nullptr);
  const ColorImage image = LoadImage("indoor_nyu_sample.png");  // 512x424
  auto dets = model->Detect(image);
  ASSERT_TRUE(dets.ok()) << dets.status().ToString();
  for (const Detection& d : *dets)
    std::cout << model->config().name << ": " << ClassName(*model, d.class_id) << " " << d.score << " [" << d.x0
              << ", " << d.y0 << ", " << d.x1 << ", " << d.y1 << "]\n";
  bool sofa = false;
  for (const Detection& d : *dets) sofa |= ClassName(*model, d.class_id) == "sofa";
  EXPECT_TRUE(sofa);  // README: sofa .67 at 320
  auto raw = model->Forward(image);
  ASSERT_TRUE(raw.ok());
  ASSERT_EQ(raw->tensors.size(), 6u);
  // README: per stride s, L = (320/s)^2 rows; L x 80 sigmoid scores, L x 32 = 4 sides x 8 bins;
  // distance = sum softmax(bins) * k * s from the centre (x*s + 0.5*(s-1)); plain resize.
  std::vector<RefBox> cand;
  for (int s : {8, 16, 32}) {
    const int g = 320 / s, L = g * g;
    const Tensor *scores = nullptr, *boxes = nullptr;
    for (const Tensor& t : raw->tensors) {
      if (t.data.size() == size_t(L) * 80 && t.shape.back() == 80) scores = &t;
      if (t.data.size() == size_t(L) * 32 && t.shape.back() == 32) boxes = &t;
    }
    ASSERT_TRUE(scores != nullptr && boxes != nullptr) << "stride " << s;
    for (int i = 0; i < L; ++i) {
      int cls = 0;
      for (int c = 0; c < 80; ++c)
        if (scores->data[size_t(i) * 80 + c] > scores->data[size_t(i) * 80 + cls]) cls = c;
      const double score = scores->data[size_t(i) * 80 + cls];
      if (score < 0.35) continue;
      double dist[4];
      for (int side = 0; side < 4; ++side) {
        double mx = -1e30, sum = 0, e = 0;
        for (int k = 0; k < 8; ++k) mx = std::max(mx, double(boxes->data[size_t(i) * 32 + side * 8 + k]));
        for (int k = 0; k < 8; ++k) sum += std::exp(boxes->data[size_t(i) * 32 + side * 8 + k] - mx);
        for (int k = 0; k < 8; ++k) e += std::exp(boxes->data[size_t(i) * 32 + side * 8 + k] - mx) / sum * k;
        dist[side] = e * s;
      }
      const double cx = (i % g) * s + 0.5 * (s - 1), cy = (i / g) * s + 0.5 * (s - 1);
      const double sx = 320.0 / 512, sy = 320.0 / 424;
      cand.push_back(
          Clip({(cx - dist[0]) / sx, (cy - dist[1]) / sy, (cx + dist[2]) / sx, (cy + dist[3]) / sy, score, cls}, 512, 424));
    }
  }
  ExpectSameBoxes(RefNms(cand, 0.45), *dets);
}

TEST(BadInputRealdata, ErrorsNameTheFile) {
  SEMSLAM_REQUIRE_PATH(SharedModelsDir() / "espnetv2_voc" / "espnetv2_s2.0_pascal_384.onnx");
  const fs::path dir = ScratchDir();
  // 1. A model file that does not load.
  {
    std::ofstream(dir / "broken.onnx") << "this is not an ONNX protobuf";
    std::ofstream(dir / "broken.yaml") << "task: segmentation\nmodel: broken.onnx\n"
                                          "input: {width: 64, height: 64}\nclasses: [a, b]\n";
    auto config = LoadModelConfig(dir / "broken.yaml", dir);
    ASSERT_TRUE(config.ok()) << config.status().ToString();
    auto model = CreateModel(*config);
    ASSERT_FALSE(model.ok());
    EXPECT_NE(model.status().message().find((dir / "broken.onnx").string()), std::string::npos)
        << model.status().message();
  }
  // 2. An output shape that does not fit the config: ESPNetv2 declared with 5 classes.
  {
    std::ofstream(dir / "wrong_classes.yaml")
        << "task: segmentation\nmodel: espnetv2_voc/espnetv2_s2.0_pascal_384.onnx\n"
           "input: {width: 384, height: 384, color_order: rgb, scale: 0.0039}\nclasses: [a, b, c, d, e]\n";
    auto config = LoadModelConfig(dir / "wrong_classes.yaml", SharedModelsDir());
    ASSERT_TRUE(config.ok()) << config.status().ToString();
    auto model = CreateModel(*config);
    ASSERT_TRUE(model.ok()) << model.status().ToString();
    auto seg = (*model)->Segment(ColorImage(64, 48, 3, 100));
    ASSERT_FALSE(seg.ok());
    const std::string& msg = seg.status().message();
    EXPECT_NE(msg.find("espnetv2_s2.0_pascal_384.onnx"), std::string::npos) << msg;
    EXPECT_NE(msg.find("wrong_classes.yaml"), std::string::npos) << msg;
    EXPECT_NE(msg.find("1x21x384x384"), std::string::npos) << msg;
  }
  // 3. A missing class file.
  {
    std::ofstream(dir / "no_classes.yaml") << "task: segmentation\nmodel: espnetv2_voc/espnetv2_s2.0_pascal_384.onnx\n"
                                              "input: {width: 384, height: 384}\nclass_file: espnetv2_voc/nope.txt\n";
    auto config = LoadModelConfig(dir / "no_classes.yaml", SharedModelsDir());
    ASSERT_FALSE(config.ok());
    EXPECT_NE(config.status().message().find("nope.txt"), std::string::npos) << config.status().message();
  }
}

}  // namespace
}  // namespace semslam::segmentation
