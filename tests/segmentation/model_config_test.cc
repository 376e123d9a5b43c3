#include "semslam/segmentation/model_config.h"

#include <fstream>

#include <gtest/gtest.h>

#include "semslam/core/label_set.h"
#include "test_paths.h"

namespace semslam::segmentation {
namespace {

namespace fs = std::filesystem;
using semslam::testing::ScratchDir;
using semslam::testing::SourceDir;

void Write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

TEST(ModelConfig, ParsesEveryField) {
  const fs::path dir = ScratchDir();
  fs::create_directories(dir / "models" / "m");
  Write(dir / "models" / "m" / "names.txt", "background\nsofa\ndiningtable\n\n");
  Write(dir / "map.yaml", "background: unknown\nsofa: sofa\ndiningtable: table\n");
  Write(dir / "c.yaml",
        "name: test\ntask: segmentation\nmodel: m/net.onnx\n"
        "input: {width: 64, height: 32, color_order: bgr, scale: 0.5, mean: [1, 2, 3], std: 2, resize: letterbox_center,"
        " interpolation: area, pad_value: 7}\n"
        "output: {layout: nhwc, probabilities: true}\nclass_file: m/names.txt\nlabel_map: map.yaml\n");
  auto c = LoadModelConfig(dir / "c.yaml", dir / "models");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->name, "test");
  EXPECT_EQ(c->framework, Framework::kOnnx);
  EXPECT_EQ(c->model_path, dir / "models" / "m" / "net.onnx");
  EXPECT_EQ(c->input.width, 64);
  EXPECT_EQ(c->input.height, 32);
  EXPECT_FALSE(c->input.rgb);
  EXPECT_EQ(c->input.mean[2], 3);
  EXPECT_EQ(c->input.std[1], 2);
  EXPECT_EQ(c->input.resize, ResizeMode::kLetterboxCenter);
  EXPECT_EQ(c->input.interpolation, Interpolation::kArea);
  EXPECT_EQ(c->input.pad_value, 7);
  EXPECT_TRUE(c->decoder.nhwc);
  EXPECT_TRUE(c->decoder.probabilities);
  ASSERT_EQ(c->class_names.size(), 3u);
  EXPECT_EQ(c->indoor_map, (std::vector<uint16_t>{indoor::kUnknown, indoor::kSofa, indoor::kTable}));
  const LabelSet set = c->ModelLabelSet();
  ASSERT_EQ(set.size(), 3u);
  EXPECT_EQ(set.FindById(1)->name, "sofa");
}

TEST(ModelConfig, ShippedConfigsLoadAgainstAFakeModelsRoot) {
  // The class files live beside the models; a fake root with those files is enough to parse.
  const fs::path root = ScratchDir();
  for (const char* d : {"espnetv2_voc", "yolox_nano", "yolo_fastest", "nanodet_m"}) fs::create_directories(root / d);
  std::string voc;
  for (int i = 0; i < 21; ++i) voc += "c" + std::to_string(i) + "\n";
  std::string coco;
  for (int i = 0; i < 80; ++i) coco += (i == 0 ? std::string("person") : "k" + std::to_string(i)) + "\n";
  Write(root / "espnetv2_voc" / "classes.txt", voc);
  for (const char* d : {"yolox_nano", "yolo_fastest", "nanodet_m"}) Write(root / d / "coco.names", coco);
  for (const auto& e : fs::directory_iterator(SourceDir() / "configs" / "models")) {
    auto c = LoadModelConfig(e.path(), root);
    ASSERT_TRUE(c.ok()) << e.path() << ": " << c.status().ToString();
    EXPECT_FALSE(c->indoor_map.empty()) << e.path();
    if (c->task == ModelTask::kDetection) {
      EXPECT_EQ(c->num_classes(), 80u);
      EXPECT_EQ(c->indoor_map[0], indoor::kPerson);
    }
  }
}

TEST(ModelConfig, LabelMapsCoverTheirClassLists) {
  // Every VOC class maps to an indoor class; sofa/chair/table/tv/plant/bottle/person as documented.
  const std::vector<std::string> voc = {"background", "aeroplane", "bicycle", "bird", "boat", "bottle", "bus",
                                        "car", "cat", "chair", "cow", "diningtable", "dog", "horse", "motorbike",
                                        "person", "pottedplant", "sheep", "sofa", "train", "tvmonitor"};
  auto map = LoadIndoorMap(SourceDir() / "configs" / "label_maps" / "voc_to_indoor.yaml", voc);
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  EXPECT_EQ((*map)[0], indoor::kUnknown);
  EXPECT_EQ((*map)[5], indoor::kBottle);
  EXPECT_EQ((*map)[9], indoor::kChair);
  EXPECT_EQ((*map)[11], indoor::kTable);
  EXPECT_EQ((*map)[15], indoor::kPerson);
  EXPECT_EQ((*map)[16], indoor::kPlant);
  EXPECT_EQ((*map)[18], indoor::kSofa);
  EXPECT_EQ((*map)[20], indoor::kTvMonitor);
  EXPECT_EQ((*map)[12], indoor::kAnimal);
  EXPECT_EQ((*map)[6], indoor::kOtherObject);
  auto coco = LoadIndoorMap(SourceDir() / "configs" / "label_maps" / "coco_to_indoor.yaml",
                            {"person", "sofa", "bed", "tvmonitor", "diningtable", "toaster"});
  ASSERT_TRUE(coco.ok());
  EXPECT_EQ(*coco, (std::vector<uint16_t>{indoor::kPerson, indoor::kSofa, indoor::kBed, indoor::kTvMonitor,
                                          indoor::kTable, indoor::kOtherObject}));
}

TEST(ModelConfig, ErrorsNameTheFileAndKey) {
  const fs::path dir = ScratchDir();
  Write(dir / "no_classes.yaml", "model: a.onnx\ninput: {width: 8, height: 8}\nclass_file: missing.txt\n");
  auto a = LoadModelConfig(dir / "no_classes.yaml", dir);
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.status().message().find("missing.txt"), std::string::npos) << a.status().message();
  EXPECT_NE(a.status().message().find("no_classes.yaml"), std::string::npos) << a.status().message();

  Write(dir / "bad_order.yaml", "model: a.onnx\ninput: {width: 8, height: 8, color_order: rgba}\nclasses: [a]\n");
  auto b = LoadModelConfig(dir / "bad_order.yaml", dir);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.status().message().find("bad_order.yaml:2"), std::string::npos) << b.status().message();
  EXPECT_NE(b.status().message().find("color_order"), std::string::npos);

  Write(dir / "bad_map.yaml", "model: a.onnx\ninput: {width: 8, height: 8}\nclasses: [a]\nlabel_map: m.yaml\n");
  Write(dir / "m.yaml", "a: spaceship\n");
  auto c = LoadModelConfig(dir / "bad_map.yaml", dir);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("m.yaml:1"), std::string::npos) << c.status().message();
  EXPECT_NE(c.status().message().find("spaceship"), std::string::npos);

  Write(dir / "darknet.yaml", "model: a.weights\ninput: {width: 8, height: 8}\ntask: detection\n"
                              "decoder: {type: darknet_yolo}\nclasses: [a]\n");
  auto d = LoadModelConfig(dir / "darknet.yaml", dir);
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.status().message().find(".cfg"), std::string::npos) << d.status().message();

  Write(dir / "mismatch.yaml", "model: a.onnx\ninput: {width: 8, height: 8}\ntask: detection\nclasses: [a]\n"
                               "decoder: {type: softmax_argmax}\n");
  EXPECT_FALSE(LoadModelConfig(dir / "mismatch.yaml", dir).ok());
  Write(dir / "stride.yaml", "model: a.onnx\ninput: {width: 20, height: 20}\ntask: detection\nclasses: [a]\n"
                             "decoder: {type: yolox, strides: [8]}\n");
  EXPECT_FALSE(LoadModelConfig(dir / "stride.yaml", dir).ok());
  EXPECT_FALSE(LoadModelConfig(dir / "does_not_exist.yaml", dir).ok());
}

// Bounded, exception-free reading (issue 14): wrong YAML structure, non-finite numbers, oversized
// files and too many classes are errors naming the file (and line), never an escaped exception.
TEST(ModelConfig, MalformedStructureAndValuesAreErrorsNamingTheFile) {
  const fs::path dir = ScratchDir();
  struct Case {
    std::string name, yaml;
    long line;
    std::string expected;
  };
  for (const Case& c :
       {Case{"scalar_input.yaml", "model: a.onnx\ninput: 5\nclasses: [a]\n", 2, "must be a mapping"},
        Case{"seq_output.yaml", "model: a.onnx\ninput: {width: 8, height: 8}\noutput: [1, 2]\nclasses: [a]\n", 3,
             "must be a mapping"},
        Case{"nan_mean.yaml", "model: a.onnx\ninput: {width: 8, height: 8, mean: [1, .nan, 3]}\nclasses: [a]\n", 2,
             "finite"},
        Case{"inf_pad.yaml", "model: a.onnx\ninput: {width: 8, height: 8, pad_value: .inf}\nclasses: [a]\n", 2,
             "finite"},
        Case{"big_width.yaml", "model: a.onnx\ninput: {width: 99999999999999, height: 8}\nclasses: [a]\n", 2,
             "wrong type"}}) {
    SCOPED_TRACE(c.name);
    Write(dir / c.name, c.yaml);
    const auto r = LoadModelConfig(dir / c.name, dir);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), StatusCode::kParseError);
    EXPECT_NE(r.status().message().find(c.name + ":" + std::to_string(c.line) + ":"), std::string::npos)
        << r.status().message();
    EXPECT_NE(r.status().message().find(c.expected), std::string::npos) << r.status().message();
  }
  Write(dir / "huge.yaml", "model: a.onnx\n" + std::string(2 << 20, '#') + "\n");
  const auto h = LoadModelConfig(dir / "huge.yaml", dir);
  EXPECT_EQ(h.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(h.status().message().find("huge.yaml"), std::string::npos) << h.status().message();

  // A label map whose key is a list (yaml-cpp threw from as<std::string>()).
  Write(dir / "map_cfg.yaml", "model: a.onnx\ninput: {width: 8, height: 8}\nclasses: [a]\nlabel_map: km.yaml\n");
  Write(dir / "km.yaml", "a: sofa\n[x, y]: table\n");
  const auto k = LoadModelConfig(dir / "map_cfg.yaml", dir);
  ASSERT_FALSE(k.ok());
  EXPECT_NE(k.status().message().find("km.yaml:2"), std::string::npos) << k.status().message();
}

TEST(ModelConfig, ClassFilesAreReadLineByLineAndBounded) {
  const fs::path dir = ScratchDir();
  std::string many;
  for (int i = 0; i < 70000; ++i) many += "c" + std::to_string(i) + "\n";
  Write(dir / "many.txt", many);
  const auto m = ReadClassNames(dir / "many.txt");
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.status().message().find("many.txt:65536"), std::string::npos) << m.status().message();
  Write(dir / "gap.txt", "a\n\n  \nb\n");
  const auto g = ReadClassNames(dir / "gap.txt");
  ASSERT_FALSE(g.ok());
  EXPECT_NE(g.status().message().find("gap.txt:2"), std::string::npos) << g.status().message();
  Write(dir / "tail.txt", "a\r\nb\n\n\n");
  const auto t = ReadClassNames(dir / "tail.txt");
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  EXPECT_EQ(*t, (std::vector<std::string>{"a", "b"}));
}

}  // namespace
}  // namespace semslam::segmentation
