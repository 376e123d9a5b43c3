#include "semslam/segmentation/model.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

#include "semslam/core/timer.h"

namespace semslam::segmentation {
namespace fs = std::filesystem;

Status BackendOptions::Check() const {
  if (threads < 0) return InvalidArgument("threads must be >= 0 (0 = OpenCV's default)");
  return Status::Ok();
}

namespace {

int CvInterpolation(Interpolation i) {
  switch (i) {
    case Interpolation::kLinear: return cv::INTER_LINEAR;
    case Interpolation::kArea: return cv::INTER_AREA;
    case Interpolation::kNearest: return cv::INTER_NEAREST;
  }
  return cv::INTER_LINEAR;
}

std::string FirstLine(const std::string& s) {
  const size_t n = s.find('\n');
  return n == std::string::npos ? s : s.substr(0, n);
}

class DnnModel final : public Model {
 public:
  DnnModel(ModelConfig config, BackendOptions options, cv::dnn::Net net)
      : config_(std::move(config)), options_(options), net_(std::move(net)) {
    out_names_ = net_.getUnconnectedOutLayersNames();
    for (int c = 0; c < 3; ++c) {
      const int src = config_.input.rgb ? c : 2 - c;  // network channel c reads RGB channel src
      src_channel_[c] = src;
      for (int v = 0; v < 256; ++v)
        lut_[c][v] = static_cast<float>((v * config_.input.scale - config_.input.mean[c]) / config_.input.std[c]);
      pad_[c] = static_cast<float>((config_.input.pad_value * config_.input.scale - config_.input.mean[c]) /
                                   config_.input.std[c]);
    }
  }

  const ModelConfig& config() const override { return config_; }

  Expected<RawOutput> Forward(const ColorImage& rgb, StageTimes* times) override {
    InputTransform transform;
    SEMSLAM_RETURN_IF_ERROR(Run(rgb, times, &transform));
    RawOutput raw;
    raw.transform = transform;
    for (size_t i = 0; i < outs_.size(); ++i) {
      const TensorView v = View(i);
      raw.tensors.push_back(Tensor{v.shape, std::vector<float>(v.data, v.data + v.size()), v.name});
    }
    return raw;
  }

  Expected<SegmentationOutput> Segment(const ColorImage& rgb, int topk, StageTimes* times) override {
    if (config_.task != ModelTask::kSegmentation)
      return FailedPrecondition(config_.name + " is a detection model; Segment() needs a segmentation model");
    InputTransform transform;
    SEMSLAM_RETURN_IF_ERROR(Run(rgb, times, &transform));
    Stopwatch watch;
    auto out = DecodeSegmentation(View(0), config_.decoder, config_.num_classes(), transform, topk);
    if (!out.ok()) return WithFiles(out.status());
    if (times != nullptr) times->post_ms = watch.ElapsedMs();
    return out;
  }

  Expected<std::vector<Detection>> Detect(const ColorImage& rgb, StageTimes* times) override {
    if (config_.task != ModelTask::kDetection)
      return FailedPrecondition(config_.name + " is a segmentation model; Detect() needs a detection model");
    InputTransform transform;
    SEMSLAM_RETURN_IF_ERROR(Run(rgb, times, &transform));
    Stopwatch watch;
    std::vector<TensorView> views;
    for (size_t i = 0; i < outs_.size(); ++i) views.push_back(View(i));
    auto out = DecodeDetections(views, config_.decoder, config_.num_classes(), transform);
    if (!out.ok()) return WithFiles(out.status());
    if (times != nullptr) times->post_ms = watch.ElapsedMs();
    return out;
  }

 private:
  Status WithFiles(const Status& s) const {
    return Status(s.code(), config_.model_path.string() + ": " + s.message() + " (model config " +
                                (config_.source.empty() ? std::string("in code") : config_.source.string()) + ")");
  }

  TensorView View(size_t i) const {
    const cv::Mat& m = outs_[i];
    TensorView v;
    for (int d = 0; d < m.dims; ++d) v.shape.push_back(m.size[d]);
    v.data = m.ptr<float>();
    v.name = i < out_names_.size() ? out_names_[i] : std::to_string(i);
    return v;
  }

  Status Run(const ColorImage& rgb, StageTimes* times, InputTransform* transform) {
    if (rgb.empty() || rgb.channels() != 3) return InvalidArgument("expected a non-empty 3-channel RGB image");
    Stopwatch watch;
    *transform = InputTransform::For(config_.input, rgb.width(), rgb.height());
    if (options_.fast_path) {
      PreprocessFast(rgb, *transform);
    } else {
      PreprocessPlain(rgb, *transform);
    }
    if (times != nullptr) times->pre_ms = watch.ElapsedMs();
    watch.Restart();
    try {
      net_.setInput(blob_);
      net_.forward(outs_, out_names_);
    } catch (const cv::Exception& e) {
      return WithFiles(FailedPrecondition("forward pass failed: " + FirstLine(e.what())));
    }
    if (times != nullptr) times->infer_ms = watch.ElapsedMs();
    for (size_t i = 0; i < outs_.size(); ++i) {
      if (outs_[i].type() != CV_32F) return WithFiles(FailedPrecondition("output " + std::to_string(i) + " is not float32"));
      if (!outs_[i].isContinuous()) outs_[i] = outs_[i].clone();
    }
    return Status::Ok();
  }

  // Resized (or letterboxed) 8-bit RGB image of the network's input size.
  void ResizeInto(const ColorImage& rgb, const InputTransform& t, cv::Mat* canvas, cv::Rect* roi) {
    const cv::Mat src(rgb.height(), rgb.width(), CV_8UC3, const_cast<uint8_t*>(rgb.data()));
    const int W = config_.input.width, H = config_.input.height;
    const int new_w = static_cast<int>(std::lround(t.scale_x * rgb.width()));
    const int new_h = static_cast<int>(std::lround(t.scale_y * rgb.height()));
    *roi = cv::Rect(static_cast<int>(t.offset_x), static_cast<int>(t.offset_y), std::min(new_w, W), std::min(new_h, H));
    if (roi->width == src.cols && roi->height == src.rows) {
      resized_ = src;
    } else {
      cv::resize(src, resized_, roi->size(), 0, 0, CvInterpolation(config_.input.interpolation));
    }
    (void)canvas;
  }

  // Per-channel lookup table straight from the 8-bit image into the reused NCHW blob.
  void PreprocessFast(const ColorImage& rgb, const InputTransform& t) {
    const int W = config_.input.width, H = config_.input.height;
    const int sizes[4] = {1, 3, H, W};
    if (blob_.dims != 4 || blob_.size[2] != H || blob_.size[3] != W) blob_.create(4, sizes, CV_32F);
    cv::Rect roi;
    ResizeInto(rgb, t, nullptr, &roi);
    float* planes[3];
    for (int c = 0; c < 3; ++c) planes[c] = blob_.ptr<float>(0, c);
    const size_t plane = static_cast<size_t>(W) * H;
    if (roi.width != W || roi.height != H)
      for (int c = 0; c < 3; ++c) std::fill(planes[c], planes[c] + plane, pad_[c]);
    for (int y = 0; y < roi.height; ++y) {
      const uint8_t* p = resized_.ptr<uint8_t>(y);
      const size_t base = static_cast<size_t>(y + roi.y) * W + roi.x;
      for (int c = 0; c < 3; ++c) {
        const float* lut = lut_[c].data();
        const int sc = src_channel_[c];
        float* dst = planes[c] + base;
        for (int x = 0; x < roi.width; ++x) dst[x] = lut[p[3 * x + sc]];
      }
    }
  }

  // The textbook path: colour conversion, float conversion, mean/std, blobFromImage.
  void PreprocessPlain(const ColorImage& rgb, const InputTransform& t) {
    const int W = config_.input.width, H = config_.input.height;
    cv::Rect roi;
    ResizeInto(rgb, t, nullptr, &roi);
    cv::Mat canvas(H, W, CV_8UC3, cv::Scalar::all(config_.input.pad_value));
    resized_.copyTo(canvas(roi));
    cv::Mat ordered;
    if (config_.input.rgb) ordered = canvas; else cv::cvtColor(canvas, ordered, cv::COLOR_RGB2BGR);
    cv::Mat f;
    ordered.convertTo(f, CV_32F, config_.input.scale);
    const auto& m = config_.input.mean;
    const auto& s = config_.input.std;
    cv::subtract(f, cv::Scalar(m[0], m[1], m[2]), f);
    cv::divide(f, cv::Scalar(s[0], s[1], s[2]), f);
    blob_ = cv::dnn::blobFromImage(f);
  }

  ModelConfig config_;
  BackendOptions options_;
  cv::dnn::Net net_;
  std::vector<std::string> out_names_;
  std::array<std::array<float, 256>, 3> lut_{};
  std::array<int, 3> src_channel_{0, 1, 2};
  std::array<float, 3> pad_{0, 0, 0};
  cv::Mat resized_;
  cv::Mat blob_;
  std::vector<cv::Mat> outs_;
};

}  // namespace

Expected<std::unique_ptr<Model>> CreateModel(const ModelConfig& config, const BackendOptions& options) {
  SEMSLAM_RETURN_IF_ERROR(config.Check());
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  const std::string where =
      config.source.empty() ? std::string() : " (model config " + config.source.string() + ")";
  const std::string hint = config.search_hint.empty() ? std::string() : "; " + config.search_hint;
  if (!fs::is_regular_file(config.model_path))
    return NotFound("model file " + config.model_path.string() + " does not exist" + where + hint);
  if (!config.config_path.empty() && !fs::is_regular_file(config.config_path))
    return NotFound("model file " + config.config_path.string() + " does not exist" + where + hint);
  if (options.threads > 0) cv::setNumThreads(options.threads);
  cv::dnn::Net net;
  try {
    const std::string model = config.model_path.string(), cfg = config.config_path.string();
    switch (config.framework) {
      case Framework::kOnnx: net = cv::dnn::readNetFromONNX(model); break;
      case Framework::kDarknet: net = cv::dnn::readNetFromDarknet(cfg, model); break;
      case Framework::kCaffe: net = cv::dnn::readNetFromCaffe(cfg, model); break;
      case Framework::kTensorflow: net = cv::dnn::readNetFromTensorflow(model, cfg); break;
      case Framework::kTorch: net = cv::dnn::readNetFromTorch(model); break;
    }
  } catch (const cv::Exception& e) {
    return FailedPrecondition("cannot load model file " + config.model_path.string() + " as " +
                              FrameworkName(config.framework) + where + ": " + FirstLine(e.what()));
  }
  if (net.empty())
    return FailedPrecondition("cannot load model file " + config.model_path.string() + " as " +
                              FrameworkName(config.framework) + where + ": OpenCV returned an empty network");
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  return std::unique_ptr<Model>(new DnnModel(config, options, std::move(net)));
}

}  // namespace semslam::segmentation
