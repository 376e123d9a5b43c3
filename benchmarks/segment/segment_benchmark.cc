// segment benchmark: ms per frame of every shipped model config on N frames of 7-Scenes
// RedKitchen, ours (semslam::segmentation: fixed thread count, lookup-table preprocessing into
// a reused blob, decoding straight from the network's output buffers, optional smaller input)
// against OpenCV dnn's plain default path (readNet, blobFromImage per the model README,
// forward(), argmax over a cv::Mat / the same box decoder), and the label agreement of the two.
// The two alternate frame by frame; medians of wall and of process CPU time.
//
//   segment_benchmark [--data DIR] [--models_root DIR] [--configs DIR] [--frames N] [--threads N]
//                     [--only NAME,NAME,...]   (config stems, e.g. espnetv2_voc,yolox_nano)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "semslam/io/image_io.h"
#include "semslam/segmentation/model.h"

namespace fs = std::filesystem;
using namespace semslam;
using namespace semslam::segmentation;

namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

double NowMs() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Process CPU time (all threads): on a machine shared with other jobs wall time measures the
// load as much as the code; CPU time measures the work done.
double CpuMs() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

// The baseline: what the model README / an OpenCV sample does, no tuning.
struct Baseline {
  cv::dnn::Net net;
  ModelConfig config;
  double pre_ms = 0;

  explicit Baseline(const ModelConfig& c) : config(c) {
    net = c.framework == Framework::kDarknet
              ? cv::dnn::readNetFromDarknet(c.config_path.string(), c.model_path.string())
              : cv::dnn::readNet(c.model_path.string());
  }

  std::vector<cv::Mat> Forward(const cv::Mat& bgr, InputTransform* t) {
    const InputSpec& in = config.input;
    const double t0 = NowMs();
    *t = InputTransform::For(in, bgr.cols, bgr.rows);
    cv::Mat blob;
    if (in.resize == ResizeMode::kStretch) {
      cv::Mat resized;
      cv::resize(bgr, resized, cv::Size(in.width, in.height), 0, 0,
                 in.interpolation == Interpolation::kArea ? cv::INTER_AREA : cv::INTER_LINEAR);
      cv::Mat img;
      if (in.rgb)
        cv::cvtColor(resized, img, cv::COLOR_BGR2RGB);
      else
        img = resized;
      img.convertTo(img, CV_32F, in.scale);
      img -= cv::Scalar(in.mean[0], in.mean[1], in.mean[2]);
      cv::divide(img, cv::Scalar(in.std[0], in.std[1], in.std[2]), img);
      blob = cv::dnn::blobFromImage(img);
    } else {  // YOLOX letterbox at the top-left on 114
      const double r = std::min(double(in.width) / bgr.cols, double(in.height) / bgr.rows);
      cv::Mat resized;
      cv::resize(bgr, resized, cv::Size(int(std::lround(bgr.cols * r)), int(std::lround(bgr.rows * r))));
      cv::Mat canvas(in.height, in.width, CV_8UC3, cv::Scalar::all(in.pad_value));
      resized.copyTo(canvas(cv::Rect(0, 0, resized.cols, resized.rows)));
      blob = cv::dnn::blobFromImage(canvas, in.scale, cv::Size(), cv::Scalar(), in.rgb);
    }
    pre_ms = NowMs() - t0;
    net.setInput(blob);
    std::vector<cv::Mat> outs;
    net.forward(outs, net.getUnconnectedOutLayersNames());
    return outs;
  }
};

std::vector<TensorView> Views(const std::vector<cv::Mat>& outs) {
  std::vector<TensorView> v;
  for (const cv::Mat& m : outs) {
    TensorView t;
    for (int d = 0; d < m.dims; ++d) t.shape.push_back(m.size[d]);
    t.data = m.ptr<float>();
    v.push_back(t);
  }
  return v;
}

// Plain argmax over the 1 x C x H x W logits with cv::Mat ops, nearest resize to the frame.
cv::Mat BaselineLabels(const cv::Mat& out, int frame_w, int frame_h) {
  const int C = out.size[1], H = out.size[2], W = out.size[3];
  cv::Mat best(H, W, CV_32F, cv::Scalar(-1e30)), arg(H, W, CV_16U, cv::Scalar(0));
  for (int c = 0; c < C; ++c) {
    cv::Mat plane(H, W, CV_32F, const_cast<float*>(out.ptr<float>(0, c)));
    cv::Mat mask = plane > best;
    plane.copyTo(best, mask);
    arg.setTo(c, mask);
  }
  cv::Mat labels;
  cv::resize(arg, labels, cv::Size(frame_w, frame_h), 0, 0, cv::INTER_NEAREST);
  return labels;
}

double BoxAgreement(const std::vector<Detection>& ref, const std::vector<Detection>& got) {
  if (ref.empty() && got.empty()) return 1.0;
  size_t matched = 0;
  std::vector<bool> used(got.size(), false);
  for (const Detection& r : ref)
    for (size_t i = 0; i < got.size(); ++i)
      if (!used[i] && got[i].class_id == r.class_id && IoU(r, got[i]) > 0.5) {
        used[i] = true;
        ++matched;
        break;
      }
  return double(matched) / std::max(ref.size(), got.size());
}

}  // namespace

int main(int argc, char** argv) {
  fs::path data = fs::path(SEMSLAM_SOURCE_DIR) / ".." / "shared" / "data" / "7scenes_redkitchen";
  fs::path models_root = DefaultModelsRoot();
  fs::path configs = fs::path(SEMSLAM_SOURCE_DIR) / "configs" / "models";
  int frames = 100, threads = 2;
  std::string only;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--data")
      data = v;
    else if (a == "--models_root")
      models_root = v;
    else if (a == "--configs")
      configs = v;
    else if (a == "--frames")
      frames = std::stoi(v);
    else if (a == "--threads")
      threads = std::stoi(v);
    else if (a == "--only")
      only = v;
    else {
      std::cerr << "unknown option " << a << "\n";
      return 2;
    }
  }
  std::vector<fs::path> files;
  for (int i = 0; i < frames; ++i) {
    char name[64];
    std::snprintf(name, sizeof(name), "frame-%06d.color.jpg", i * 5);  // spread over frames 0..495
    if (fs::exists(data / name)) files.push_back(data / name);
  }
  if (files.empty()) {
    std::cerr << "segment_benchmark: no frames in " << data << " (skipped)\n";
    return 0;
  }
  std::vector<cv::Mat> bgr;
  std::vector<ColorImage> rgb;
  for (const fs::path& f : files) {
    bgr.push_back(cv::imread(f.string(), cv::IMREAD_COLOR));
    rgb.push_back(*io::ReadColorImage(f));
  }
  std::printf("segment benchmark: %zu frames of %s (640x480), OpenCV %s, %d cores visible\n", files.size(),
              data.string().c_str(), CV_VERSION, cv::getNumberOfCPUs());
  std::printf(
      "baseline: readNet + blobFromImage per README + forward (OpenCV default threads: %d); ours: %d threads,"
      " LUT preprocessing into a reused blob, decode from the output buffers\n",
      cv::getNumThreads(), threads);
  std::printf("%-28s %12s %12s %8s %10s  %s\n", "config", "baseline ms", "ours ms", "speedup", "agreement",
              "(median ms per frame incl. pre/post)");

  std::vector<fs::path> config_files;
  for (const auto& e : fs::directory_iterator(configs)) config_files.push_back(e.path());
  // espnetv2_voc (384x384) first: the other ESPNet inputs are also scored against its baseline.
  std::sort(config_files.begin(), config_files.end(), [](const fs::path& a, const fs::path& b) {
    const bool ra = a.stem() == "espnetv2_voc", rb = b.stem() == "espnetv2_voc";
    return ra != rb ? ra : a < b;
  });
  // Baseline labels of the 384x384 ESPNet, to score the smaller-input variants against.
  std::vector<cv::Mat> espnet384_labels;
  double espnet384_base_ms = 0;
  double espnet384_base_cpu = 0;
  for (const fs::path& cf : config_files) {
    if (!only.empty() && ("," + only + ",").find("," + cf.stem().string() + ",") == std::string::npos) continue;
    auto config = LoadModelConfig(cf, models_root);
    if (!config.ok()) {
      std::printf("%-28s skipped: %s\n", cf.stem().string().c_str(), config.status().message().c_str());
      continue;
    }
    const bool seg = config->task == ModelTask::kSegmentation;
    Baseline base(*config);
    std::vector<double> base_ms, base_pre, ours_ms, pre, inf, post, base_cpu, ours_cpu;
    std::vector<cv::Mat> base_labels;
    std::vector<std::vector<Detection>> base_boxes;
    BackendOptions options;
    options.threads = threads;
    auto model = CreateModel(*config, options);
    if (!model.ok()) {
      std::printf("%-28s skipped: %s\n", cf.stem().string().c_str(), model.status().message().c_str());
      continue;
    }
    InputTransform t;
    cv::setNumThreads(-1);     // OpenCV default for the baseline
    base.Forward(bgr[0], &t);  // warm-up
    cv::setNumThreads(threads);
    if (seg)
      (void)(*model)->Segment(rgb[0]);
    else
      (void)(*model)->Detect(rgb[0]);  // warm-up
    // Baseline and ours alternate frame by frame (and which goes first), so a change of the load
    // from other jobs on a shared machine hits both alike.
    auto run_baseline = [&](size_t i) {
      cv::setNumThreads(-1);
      const double t0 = NowMs(), c0 = CpuMs();
      std::vector<cv::Mat> outs = base.Forward(bgr[i], &t);
      if (seg) {
        base_labels.push_back(BaselineLabels(outs[0], bgr[i].cols, bgr[i].rows));
      } else {
        auto d = DecodeDetections(Views(outs), config->decoder, config->num_classes(), t);
        base_boxes.push_back(d.ok() ? *d : std::vector<Detection>{});
      }
      base_ms.push_back(NowMs() - t0);
      base_cpu.push_back(CpuMs() - c0);
      base_pre.push_back(base.pre_ms);
    };
    std::vector<Expected<SegmentationOutput>> seg_out(rgb.size(), InvalidArgument("not run"));
    std::vector<Expected<std::vector<Detection>>> det_out(rgb.size(), InvalidArgument("not run"));
    auto run_ours = [&](size_t i) {
      cv::setNumThreads(threads);
      StageTimes st;
      const double t0 = NowMs(), c0 = CpuMs();
      if (seg) {
        seg_out[i] = (*model)->Segment(rgb[i], 0, &st);
      } else {
        det_out[i] = (*model)->Detect(rgb[i], &st);
      }
      ours_ms.push_back(NowMs() - t0);
      ours_cpu.push_back(CpuMs() - c0);
      pre.push_back(st.pre_ms);
      inf.push_back(st.infer_ms);
      post.push_back(st.post_ms);
    };
    double agree_sum = 0, agree384_sum = 0;
    for (size_t i = 0; i < rgb.size(); ++i) {
      if (i % 2 == 0) {
        run_baseline(i);
        run_ours(i);
      } else {
        run_ours(i);
        run_baseline(i);
      }
      if (seg) {
        const auto& out = seg_out[i];
        if (!out.ok()) continue;
        size_t same = 0, same384 = 0;
        const cv::Mat& ref = base_labels[i];
        for (int y = 0; y < ref.rows; ++y)
          for (int x = 0; x < ref.cols; ++x) {
            same += ref.at<uint16_t>(y, x) == out->labels.at(x, y);
            if (!espnet384_labels.empty()) same384 += espnet384_labels[i].at<uint16_t>(y, x) == out->labels.at(x, y);
          }
        agree_sum += double(same) / ref.total();
        agree384_sum += double(same384) / ref.total();
        seg_out[i] = InvalidArgument("released");  // keep memory flat
      } else if (det_out[i].ok()) {
        agree_sum += BoxAgreement(base_boxes[i], *det_out[i]);
      }
    }
    const double b = Median(base_ms), o = Median(ours_ms);
    const double bc = Median(base_cpu), oc = Median(ours_cpu);
    std::printf(
        "%-28s %12.1f %12.1f %7.2fx %9.2f%%  (CPU ms: baseline %.1f, ours %.1f, %.2fx; pre: baseline %.1f, "
        "ours %.1f; ours infer %.1f, post %.1f)",
        cf.stem().string().c_str(), b, o, b / o, 100.0 * agree_sum / rgb.size(), bc, oc, bc / oc, Median(base_pre),
        Median(pre), Median(inf), Median(post));
    if (seg && !espnet384_labels.empty() && cf.stem() != "espnetv2_voc")
      std::printf("  vs espnetv2_voc baseline (%.1f ms, CPU %.1f ms): %.2fx, CPU %.2fx, labels agree %.2f%%",
                  espnet384_base_ms, espnet384_base_cpu, espnet384_base_ms / o, espnet384_base_cpu / oc,
                  100.0 * agree384_sum / rgb.size());
    std::printf("\n");
    if (cf.stem() == "espnetv2_voc") {
      espnet384_labels = base_labels;
      espnet384_base_ms = b;
      espnet384_base_cpu = bc;
    }
    std::fflush(stdout);
  }
  return 0;
}
