#include "semslam/segmentation/model_config.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <type_traits>
#include <unordered_map>

#include <yaml-cpp/yaml.h>

#include "semslam/core/file_util.h"
#include "semslam/io/label_map.h"

namespace semslam::segmentation {
namespace fs = std::filesystem;

const char* ModelTaskName(ModelTask task) {
  return task == ModelTask::kSegmentation ? "segmentation" : "detection";
}

const char* FrameworkName(Framework f) {
  switch (f) {
    case Framework::kOnnx: return "onnx";
    case Framework::kDarknet: return "darknet";
    case Framework::kCaffe: return "caffe";
    case Framework::kTensorflow: return "tensorflow";
    case Framework::kTorch: return "torch";
  }
  return "?";
}

const char* DecoderKindName(DecoderKind kind) {
  switch (kind) {
    case DecoderKind::kSoftmaxArgmax: return "softmax_argmax";
    case DecoderKind::kYolox: return "yolox";
    case DecoderKind::kDarknetYolo: return "darknet_yolo";
    case DecoderKind::kNanodet: return "nanodet";
  }
  return "?";
}

LabelSet ModelConfig::ModelLabelSet() const {
  const LabelSet indoor_set = IndoorLabelSet();
  LabelSet set;
  for (size_t i = 0; i < class_names.size(); ++i) {
    LabelInfo info;
    info.id = static_cast<uint16_t>(i);
    info.name = class_names[i];
    if (!indoor_map.empty()) {
      info.rgb = indoor_set.Color(indoor_map[i]);
      if (indoor_map[i] == indoor::kOtherObject) info.rgb = LabelSet().Color(info.id);
    } else {
      info.rgb = i == 0 && task == ModelTask::kSegmentation ? std::array<uint8_t, 3>{0, 0, 0} : set.Color(info.id);
    }
    if (!set.Add(info).ok()) {  // duplicated name: keep the id unique
      info.name += "_" + std::to_string(i);
      (void)set.Add(info);
    }
  }
  return set;
}

Status ModelConfig::Check() const {
  const std::string where = source.empty() ? std::string("model config") : source.string();
  if (model_path.empty()) return InvalidArgument(where + ": 'model' (the network file) is required");
  if (input.width <= 0 || input.height <= 0)
    return InvalidArgument(where + ": input.width and input.height must be positive, got " +
                           std::to_string(input.width) + "x" + std::to_string(input.height));
  if (!(input.scale > 0) || !std::isfinite(input.scale))
    return InvalidArgument(where + ": input.scale must be positive");
  for (double s : input.std)
    if (!(s > 0) || !std::isfinite(s)) return InvalidArgument(where + ": input.std entries must be positive");
  if (class_names.empty()) return InvalidArgument(where + ": no class names (set 'classes' or 'class_file')");
  if (class_names.size() > 65535) return InvalidArgument(where + ": more than 65535 classes");
  if (!indoor_map.empty() && indoor_map.size() != class_names.size())
    return Internal(where + ": indoor map size differs from the class count");
  if (!(decoder.score_threshold >= 0 && decoder.score_threshold <= 1))
    return InvalidArgument(where + ": decoder.score_threshold must be in [0, 1]");
  if (!(decoder.nms_threshold >= 0 && decoder.nms_threshold <= 1))
    return InvalidArgument(where + ": decoder.nms_threshold must be in [0, 1]");
  if (decoder.max_detections < 0) return InvalidArgument(where + ": decoder.max_detections must be >= 0");
  const bool seg_decoder = decoder.kind == DecoderKind::kSoftmaxArgmax;
  if (seg_decoder != (task == ModelTask::kSegmentation))
    return InvalidArgument(where + ": decoder '" + DecoderKindName(decoder.kind) + "' does not fit task '" +
                           ModelTaskName(task) + "'");
  if (decoder.kind == DecoderKind::kYolox || decoder.kind == DecoderKind::kNanodet) {
    if (decoder.strides.empty()) return InvalidArgument(where + ": decoder.strides must not be empty");
    for (int s : decoder.strides)
      if (s <= 0 || input.width % s != 0 || input.height % s != 0)
        return InvalidArgument(where + ": decoder stride " + std::to_string(s) + " does not divide the input size");
  }
  if (decoder.kind == DecoderKind::kNanodet && decoder.reg_max < 1)
    return InvalidArgument(where + ": decoder.reg_max must be >= 1");
  if (framework == Framework::kDarknet && config_path.empty())
    return InvalidArgument(where + ": a Darknet model needs 'config' (the .cfg file)");
  return Status::Ok();
}

namespace {

// Model configs and label maps are small; yaml-cpp's node tree costs many times the text, so a
// larger file is refused before it is parsed.
constexpr uintmax_t kMaxYamlBytes = uintmax_t{1} << 20;
constexpr size_t kMaxClasses = 65535;

// Loads a small YAML file: NotFound when missing, an error naming the file when larger than
// kMaxYamlBytes or not YAML.
Expected<YAML::Node> LoadSmallYaml(const fs::path& path, const std::string& what) {
  if (!fs::exists(path)) return NotFound(what + " " + path.string() + " does not exist");
  std::error_code ec;
  const uintmax_t size = fs::file_size(path, ec);
  if (!ec && size > kMaxYamlBytes)
    return InvalidArgument(path.string() + ": " + std::to_string(size) + " bytes is more than a " + what +
                           " may have (1 MiB)");
  auto text = ReadFileToString(path);
  if (!text.ok()) return text.status();
  if (text->size() > kMaxYamlBytes)
    return InvalidArgument(path.string() + ": more than a " + what + " may have (1 MiB)");
  try {
    return YAML::Load(*text);
  } catch (const YAML::Exception& e) {
    return ParseError(path.string(), e.mark.line + 1, e.msg);
  }
}

}  // namespace

Expected<std::vector<std::string>> ReadClassNames(const fs::path& path) {
  if (!fs::exists(path)) return NotFound("class file " + path.string() + " does not exist");
  auto text = ReadFileToString(path);
  if (!text.ok()) return text.status();
  // One line at a time: at most kMaxClasses names are kept, an empty line is an error unless
  // only empty lines follow it.
  std::vector<std::string> names;
  std::istringstream in(*text);
  long first_empty = 0;
  std::string raw;
  for (long line = 1; std::getline(in, raw); ++line) {
    std::string name = Trim(raw);
    if (name.empty()) {
      if (first_empty == 0) first_empty = line;
      continue;
    }
    if (first_empty != 0) return ParseError(path.string(), first_empty, "empty class name");
    if (names.size() == kMaxClasses)
      return ParseError(path.string(), line, "more than " + std::to_string(kMaxClasses) + " class names");
    names.push_back(std::move(name));
  }
  if (names.empty()) return ParseError(path.string(), 0, "no class names");
  return names;
}

Expected<std::vector<uint16_t>> LoadIndoorMap(const fs::path& path, const std::vector<std::string>& class_names) {
  SEMSLAM_ASSIGN_OR_RETURN(const io::LabelMapFile file, io::ReadLabelMap(path));
  SEMSLAM_ASSIGN_OR_RETURN(const auto resolved,
                           io::ResolveLabelMap(file, class_names, IndoorLabelSet(),
                                               "the indoor label set (docs/labels.md)", indoor::kOtherObject));
  std::vector<uint16_t> map(resolved.size(), indoor::kOtherObject);
  for (size_t i = 0; i < resolved.size(); ++i) map[i] = resolved[i].value_or(indoor::kOtherObject);
  return map;
}

namespace {

// The default models roots in the order DefaultModelsRoot tries them, absolute, each with what it is.
struct RootCandidate {
  fs::path dir;
  std::string what;
  bool usable = false;  // set (the env var) or an existing folder
};

std::vector<RootCandidate> DefaultModelsRootCandidates() {
  std::vector<RootCandidate> c;
  std::error_code ec;
  const char* env = std::getenv("SEMSLAM_MODELS_DIR");
  if (env != nullptr && *env != '\0') {
    c.push_back({fs::absolute(env, ec).lexically_normal(), "$SEMSLAM_MODELS_DIR", true});
    return c;
  }
  const fs::path from_cwd = fs::absolute(fs::path("..") / "shared" / "models", ec).lexically_normal();
  c.push_back({from_cwd, "../shared/models from the current directory", fs::is_directory(from_cwd, ec)});
#ifdef SEMSLAM_SOURCE_DIR
  const fs::path from_source = (fs::path(SEMSLAM_SOURCE_DIR) / ".." / "shared" / "models").lexically_normal();
  c.push_back({from_source, "../shared/models beside the source tree", fs::is_directory(from_source, ec)});
#endif
  return c;
}

// Why a relative path of a model config is not found: the models root it was resolved against,
// the default roots that were tried (absolute, with which exist), the config's folder (searched
// next), the option and the env var.
std::string ModelsRootHint(const fs::path& models_root, const fs::path& config_dir) {
  std::error_code ec;
  const fs::path root = fs::absolute(models_root, ec).lexically_normal();
  std::string hint = "relative paths are resolved against the models root " + root.string();
  if (root == DefaultModelsRoot()) {
    hint += " (the default; searched:";
    for (const RootCandidate& r : DefaultModelsRootCandidates())
      hint += " " + r.dir.string() + " [" + r.what + (r.usable ? "" : ", absent") + "]";
    if (!std::getenv("SEMSLAM_MODELS_DIR") || !*std::getenv("SEMSLAM_MODELS_DIR"))
      hint += "; $SEMSLAM_MODELS_DIR is not set";
    hint += ")";
  } else {
    hint += " (--models_root)";
  }
  hint += ", then the config's folder " + fs::absolute(config_dir, ec).lexically_normal().string();
  return hint + ": pass --models_root DIR (the folder holding the models) or set SEMSLAM_MODELS_DIR";
}

}  // namespace

fs::path DefaultModelsRoot() {
  const std::vector<RootCandidate> candidates = DefaultModelsRootCandidates();
  for (const RootCandidate& c : candidates)
    if (c.usable) return c.dir;
  return candidates.front().dir;  // none exists: the first, absolute, so messages name a full path
}

namespace {

struct Reader {
  std::string file;

  Status Error(const YAML::Node& node, const std::string& key, const std::string& what) const {
    return ParseError(file, node.Mark().line + 1, "'" + key + "': " + what);
  }

  template <typename T>
  Status Get(const YAML::Node& parent, const std::string& key, T* out) const {
    if (!parent.IsMap() && parent.IsDefined() && !parent.IsNull())
      return Error(parent, key, "its section must be a mapping");
    const YAML::Node node = parent[key];
    if (!node) return Status::Ok();
    try {
      *out = node.as<T>();
    } catch (const YAML::Exception&) {
      return Error(node, key, "wrong type");
    }
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(*out)) return Error(node, key, "must be a finite number");
    }
    return Status::Ok();
  }

  Status Get3(const YAML::Node& parent, const std::string& key, std::array<double, 3>* out) const {
    const YAML::Node node = parent[key];
    if (!node) return Status::Ok();
    if (node.IsScalar()) {
      double v = 0;
      SEMSLAM_RETURN_IF_ERROR(Get(parent, key, &v));
      *out = {v, v, v};
      return Status::Ok();
    }
    if (!node.IsSequence() || node.size() != 3) return Error(node, key, "expected 3 numbers");
    for (size_t i = 0; i < 3; ++i) {
      try {
        (*out)[i] = node[i].as<double>();
      } catch (const YAML::Exception&) {
        return Error(node, key, "expected 3 numbers");
      }
      if (!std::isfinite((*out)[i])) return Error(node, key, "expected 3 finite numbers");
    }
    return Status::Ok();
  }
};

fs::path Resolve(const fs::path& p, const fs::path& root) {
  if (p.empty() || p.is_absolute()) return p;
  std::error_code ec;
  return fs::absolute(root / p, ec);  // messages and later opens name a full path, whatever the cwd
}

// A relative model/config/class file: under the models root, else in the config's folder when it
// is there (a model downloaded beside its config); the models root's path when in neither.
fs::path ResolveModelFile(const fs::path& p, const fs::path& models_root, const fs::path& config_dir) {
  const fs::path in_root = Resolve(p, models_root);
  if (p.empty() || p.is_absolute()) return in_root;
  std::error_code ec;
  if (fs::is_regular_file(in_root, ec)) return in_root;
  const fs::path beside = Resolve(p, config_dir);
  return fs::is_regular_file(beside, ec) ? beside : in_root;
}

}  // namespace

namespace {

Expected<ModelConfig> ParseModelConfig(const YAML::Node& root, const fs::path& yaml_path, const fs::path& models_root) {
  Reader r{yaml_path.string()};
  ModelConfig c;
  c.source = yaml_path;
  SEMSLAM_RETURN_IF_ERROR(r.Get(root, "name", &c.name));
  if (c.name.empty()) c.name = yaml_path.stem().string();

  std::string task = "segmentation";
  SEMSLAM_RETURN_IF_ERROR(r.Get(root, "task", &task));
  if (task == "segmentation") c.task = ModelTask::kSegmentation;
  else if (task == "detection") c.task = ModelTask::kDetection;
  else return r.Error(root["task"], "task", "expected segmentation or detection, got '" + task + "'");

  std::string model, second;
  SEMSLAM_RETURN_IF_ERROR(r.Get(root, "model", &model));
  SEMSLAM_RETURN_IF_ERROR(r.Get(root, "config", &second));
  if (model.empty()) return ParseError(yaml_path.string(), 0, "'model' (the network file) is required");
  c.model_path = ResolveModelFile(model, models_root, yaml_path.parent_path());
  c.config_path = ResolveModelFile(second, models_root, yaml_path.parent_path());
  if (fs::path(model).is_relative() || (!second.empty() && fs::path(second).is_relative()))
    c.search_hint = ModelsRootHint(models_root, yaml_path.parent_path());
  std::error_code ec;
  if (fs::path(model).is_relative() && !fs::is_directory(models_root, ec) && !fs::is_regular_file(c.model_path, ec))
    return NotFound(yaml_path.string() + ": model '" + model + "' not found: the models root " +
                    fs::absolute(models_root, ec).lexically_normal().string() + " does not exist; " +
                    c.search_hint);

  std::string framework = "auto";
  SEMSLAM_RETURN_IF_ERROR(r.Get(root, "framework", &framework));
  if (framework == "auto") {
    const std::string ext = c.model_path.extension().string();
    if (ext == ".onnx") framework = "onnx";
    else if (ext == ".weights") framework = "darknet";
    else if (ext == ".caffemodel") framework = "caffe";
    else if (ext == ".pb") framework = "tensorflow";
    else if (ext == ".t7" || ext == ".net") framework = "torch";
    else return ParseError(yaml_path.string(), 0, "cannot tell the framework of '" + model + "': set 'framework'");
  }
  if (framework == "onnx") c.framework = Framework::kOnnx;
  else if (framework == "darknet") c.framework = Framework::kDarknet;
  else if (framework == "caffe") c.framework = Framework::kCaffe;
  else if (framework == "tensorflow") c.framework = Framework::kTensorflow;
  else if (framework == "torch") c.framework = Framework::kTorch;
  else return r.Error(root["framework"], "framework", "expected onnx, darknet, caffe, tensorflow, torch or auto");

  if (const YAML::Node in = root["input"]) {
    SEMSLAM_RETURN_IF_ERROR(r.Get(in, "width", &c.input.width));
    SEMSLAM_RETURN_IF_ERROR(r.Get(in, "height", &c.input.height));
    std::string order = "rgb";
    SEMSLAM_RETURN_IF_ERROR(r.Get(in, "color_order", &order));
    if (order != "rgb" && order != "bgr") return r.Error(in["color_order"], "input.color_order", "expected rgb or bgr");
    c.input.rgb = order == "rgb";
    SEMSLAM_RETURN_IF_ERROR(r.Get(in, "scale", &c.input.scale));
    SEMSLAM_RETURN_IF_ERROR(r.Get3(in, "mean", &c.input.mean));
    SEMSLAM_RETURN_IF_ERROR(r.Get3(in, "std", &c.input.std));
    std::string resize = "stretch";
    SEMSLAM_RETURN_IF_ERROR(r.Get(in, "resize", &resize));
    if (resize == "stretch") c.input.resize = ResizeMode::kStretch;
    else if (resize == "letterbox") c.input.resize = ResizeMode::kLetterbox;
    else if (resize == "letterbox_center") c.input.resize = ResizeMode::kLetterboxCenter;
    else return r.Error(in["resize"], "input.resize", "expected stretch, letterbox or letterbox_center");
    std::string interp = "linear";
    SEMSLAM_RETURN_IF_ERROR(r.Get(in, "interpolation", &interp));
    if (interp == "linear") c.input.interpolation = Interpolation::kLinear;
    else if (interp == "area") c.input.interpolation = Interpolation::kArea;
    else if (interp == "nearest") c.input.interpolation = Interpolation::kNearest;
    else return r.Error(in["interpolation"], "input.interpolation", "expected linear, area or nearest");
    SEMSLAM_RETURN_IF_ERROR(r.Get(in, "pad_value", &c.input.pad_value));
  } else {
    return ParseError(yaml_path.string(), 0, "'input' (width, height, color_order, scale, mean, std) is required");
  }

  if (const YAML::Node out = root["output"]) {
    std::string layout = "nchw";
    SEMSLAM_RETURN_IF_ERROR(r.Get(out, "layout", &layout));
    if (layout != "nchw" && layout != "nhwc") return r.Error(out["layout"], "output.layout", "expected nchw or nhwc");
    c.decoder.nhwc = layout == "nhwc";
    SEMSLAM_RETURN_IF_ERROR(r.Get(out, "probabilities", &c.decoder.probabilities));
  }
  std::string decoder = c.task == ModelTask::kSegmentation ? "softmax_argmax" : "";
  if (const YAML::Node dec = root["decoder"]) {
    SEMSLAM_RETURN_IF_ERROR(r.Get(dec, "type", &decoder));
    SEMSLAM_RETURN_IF_ERROR(r.Get(dec, "score_threshold", &c.decoder.score_threshold));
    SEMSLAM_RETURN_IF_ERROR(r.Get(dec, "nms_threshold", &c.decoder.nms_threshold));
    SEMSLAM_RETURN_IF_ERROR(r.Get(dec, "class_agnostic_nms", &c.decoder.class_agnostic_nms));
    SEMSLAM_RETURN_IF_ERROR(r.Get(dec, "max_detections", &c.decoder.max_detections));
    SEMSLAM_RETURN_IF_ERROR(r.Get(dec, "strides", &c.decoder.strides));
    SEMSLAM_RETURN_IF_ERROR(r.Get(dec, "reg_max", &c.decoder.reg_max));
  }
  if (decoder == "softmax_argmax") c.decoder.kind = DecoderKind::kSoftmaxArgmax;
  else if (decoder == "yolox") c.decoder.kind = DecoderKind::kYolox;
  else if (decoder == "darknet_yolo") c.decoder.kind = DecoderKind::kDarknetYolo;
  else if (decoder == "nanodet") c.decoder.kind = DecoderKind::kNanodet;
  else
    return ParseError(yaml_path.string(), root["decoder"] ? root["decoder"].Mark().line + 1 : 0,
                      "'decoder.type': expected softmax_argmax, yolox, darknet_yolo or nanodet, got '" + decoder + "'");

  if (const YAML::Node classes = root["classes"]) {
    SEMSLAM_RETURN_IF_ERROR(r.Get(root, "classes", &c.class_names));
  } else {
    std::string class_file;
    SEMSLAM_RETURN_IF_ERROR(r.Get(root, "class_file", &class_file));
    if (class_file.empty()) return ParseError(yaml_path.string(), 0, "set 'classes' (a list) or 'class_file'");
    auto names = ReadClassNames(ResolveModelFile(class_file, models_root, yaml_path.parent_path()));
    if (!names.ok() && names.status().code() == StatusCode::kNotFound && fs::path(class_file).is_relative())
      return NotFound(yaml_path.string() + ": class_file '" + class_file + "' not found: " +
                      names.status().message() + "; " + ModelsRootHint(models_root, yaml_path.parent_path()));
    if (!names.ok()) return names.status().WithContext(yaml_path.string());
    c.class_names = std::move(*names);
  }
  std::string label_map;
  SEMSLAM_RETURN_IF_ERROR(r.Get(root, "label_map", &label_map));
  if (!label_map.empty()) {
    auto map = LoadIndoorMap(Resolve(label_map, yaml_path.parent_path()), c.class_names);
    if (!map.ok()) return map.status().WithContext(yaml_path.string());
    c.indoor_map = std::move(*map);
  }
  SEMSLAM_RETURN_IF_ERROR(c.Check());
  return c;
}

}  // namespace

Expected<ModelConfig> LoadModelConfig(const fs::path& yaml_path, const fs::path& models_root) {
  SEMSLAM_ASSIGN_OR_RETURN(const YAML::Node root, LoadSmallYaml(yaml_path, "model config"));
  if (!root.IsMap()) return ParseError(yaml_path.string(), 0, "expected a YAML map (see docs/tools/segment.md)");
  try {
    return ParseModelConfig(root, yaml_path, models_root);
  } catch (const YAML::Exception& e) {
    // A section of the wrong kind (e.g. "input: 5" indexed as a map) throws inside yaml-cpp.
    return ParseError(yaml_path.string(), e.mark.line + 1, "unexpected YAML structure: " + e.msg);
  }
}

}  // namespace semslam::segmentation
