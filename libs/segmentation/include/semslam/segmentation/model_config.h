// ModelConfig: a network described by a small YAML file (configs/models/*.yaml): which file to
// load, how to preprocess a frame into its input blob, how its outputs are laid out and decoded,
// its class names and how they map into semslam's indoor label set (docs/tools/segment.md).
//
//   name: espnetv2_s2.0_voc_384
//   task: segmentation                  # segmentation | detection
//   framework: onnx                     # onnx | darknet | caffe | tensorflow | torch | auto (by extension)
//   model: espnetv2_voc/espnetv2_s2.0_pascal_384.onnx   # relative to --models_root
//   config: ""                          # second file (Darknet .cfg, Caffe .prototxt, TF .pbtxt), same root
//   input: {width: 384, height: 384, color_order: rgb, scale: 0.003921568627, mean: [0.485, 0.456, 0.406],
//           std: [0.229, 0.224, 0.225], resize: stretch, interpolation: linear, pad_value: 114}
//   output: {layout: nchw, probabilities: false}     # segmentation: nchw | nhwc; logits or probabilities
//   decoder: {type: softmax_argmax, score_threshold: 0.3, nms_threshold: 0.45, strides: [8, 16, 32], reg_max: 7}
//   class_file: espnetv2_voc/classes.txt              # or classes: [background, aeroplane, ...]
//   label_map: ../label_maps/voc_to_indoor.yaml       # relative to this config file
//
// `mean` and `std` are per network input channel (in `color_order`), applied after `scale`:
// input = (pixel * scale - mean) / std.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "semslam/core/label_set.h"
#include "semslam/core/status.h"

namespace semslam::segmentation {

enum class ModelTask { kSegmentation, kDetection };
enum class Framework { kOnnx, kDarknet, kCaffe, kTensorflow, kTorch };
enum class ResizeMode {
  kStretch,          // resize to width x height, aspect not kept
  kLetterbox,        // keep aspect, paste at the top-left of a pad_value canvas (YOLOX)
  kLetterboxCenter,  // keep aspect, centred on the canvas
};
enum class Interpolation { kLinear, kArea, kNearest };
enum class DecoderKind {
  kSoftmaxArgmax,  // segmentation: per-pixel class scores (logits or probabilities)
  kYolox,          // 1 x N x (5 + C) grid outputs, strides 8/16/32 (YOLOX >= 0.1.1, no sigmoid needed)
  kDarknetYolo,    // OpenCV Region layers: rows [cx, cy, w, h (relative), obj, C class scores]
  kNanodet,        // per stride: L x C sigmoid scores and L x 4(reg_max+1) distance distributions
};

const char* ModelTaskName(ModelTask task);
const char* FrameworkName(Framework f);
const char* DecoderKindName(DecoderKind kind);

struct InputSpec {
  int width = 0;
  int height = 0;
  bool rgb = true;  // colour order fed to the network: true RGB, false BGR
  double scale = 1.0;
  std::array<double, 3> mean{0, 0, 0};
  std::array<double, 3> std{1, 1, 1};
  ResizeMode resize = ResizeMode::kStretch;
  Interpolation interpolation = Interpolation::kLinear;
  double pad_value = 114.0;  // canvas value (0..255 pixel units) outside a letterboxed image
};

struct DecoderSpec {
  DecoderKind kind = DecoderKind::kSoftmaxArgmax;
  bool nhwc = false;                // segmentation output layout (default NCHW)
  bool probabilities = false;       // segmentation output already softmaxed
  double score_threshold = 0.3;     // detection: minimum class score
  double nms_threshold = 0.45;      // detection: IoU above which the weaker box is suppressed
  bool class_agnostic_nms = false;  // detection: suppress across classes
  int max_detections = 100;
  std::vector<int> strides{8, 16, 32};  // YOLOX / NanoDet feature strides
  int reg_max = 7;                      // NanoDet: bins per side = reg_max + 1
};

struct ModelConfig {
  std::string name;
  ModelTask task = ModelTask::kSegmentation;
  Framework framework = Framework::kOnnx;
  std::filesystem::path model_path;   // resolved (absolute or relative to the cwd)
  std::filesystem::path config_path;  // resolved second file, empty when none
  std::filesystem::path source;       // the YAML file this came from ("" when built in code)
  // Where relative model/config paths were looked for and the option that sets the root; named
  // by CreateModel's "does not exist" message ("" when both paths are absolute).
  std::string search_hint;
  InputSpec input;
  DecoderSpec decoder;
  std::vector<std::string> class_names;  // index = the model's class id
  // class id -> indoor label id (semslam::indoor), one entry per class; empty when no map.
  std::vector<uint16_t> indoor_map;

  size_t num_classes() const { return class_names.size(); }
  // The model's own label set (id = class index, colours: indoor colour of the mapped class when
  // a map exists, otherwise hashed).
  LabelSet ModelLabelSet() const;
  // Explains what is wrong (sizes, std == 0, no classes, thresholds out of range...).
  Status Check() const;
};

// Loads a config file; relative model/config/class_file paths are resolved against
// `models_root`, else (when the file is there and not under `models_root`) the config file's
// folder; a relative label_map against the config file's folder. Errors name the file (and the
// key) that is wrong; a class file that is missing is an error naming it and the roots searched.
Expected<ModelConfig> LoadModelConfig(const std::filesystem::path& yaml_path,
                                      const std::filesystem::path& models_root);

// One class name per line (blank lines at the end ignored). Error names the file.
Expected<std::vector<std::string>> ReadClassNames(const std::filesystem::path& path);

// A label map file (configs/label_maps/*.yaml, read by io::ReadLabelMap, the one label-map codec):
// "model class name: indoor class name" lines,
// e.g. "sofa: sofa", "diningtable: table", "background: unknown". Classes of `class_names`
// absent from the map go to indoor `other_object` (or `unknown` for background-like names when
// the map says so with "default: unknown"). Errors name the file and the unknown indoor name.
Expected<std::vector<uint16_t>> LoadIndoorMap(const std::filesystem::path& path,
                                              const std::vector<std::string>& class_names);

// Default models root: $SEMSLAM_MODELS_DIR, else "../shared/models" relative to the current
// directory when it exists, else the source tree's ../shared/models.
std::filesystem::path DefaultModelsRoot();

}  // namespace semslam::segmentation
