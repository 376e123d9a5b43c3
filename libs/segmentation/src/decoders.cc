#include "semslam/segmentation/decoders.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <opencv2/core.hpp>

#include "semslam/core/check.h"

namespace semslam::segmentation {

size_t TensorView::size() const {
  if (shape.empty()) return 0;
  size_t n = 1;
  for (int d : shape) n *= static_cast<size_t>(std::max(d, 0));
  return n;
}

std::string TensorView::ShapeString() const {
  std::string s;
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? "x" : "") + std::to_string(shape[i]);
  return s.empty() ? "(scalar)" : s;
}

InputTransform InputTransform::For(const InputSpec& spec, int frame_width, int frame_height) {
  InputTransform t;
  t.frame_width = frame_width;
  t.frame_height = frame_height;
  t.input_width = spec.width;
  t.input_height = spec.height;
  if (frame_width <= 0 || frame_height <= 0) return t;
  if (spec.resize == ResizeMode::kStretch) {
    t.scale_x = static_cast<double>(spec.width) / frame_width;
    t.scale_y = static_cast<double>(spec.height) / frame_height;
    return t;
  }
  const double r = std::min(static_cast<double>(spec.width) / frame_width,
                            static_cast<double>(spec.height) / frame_height);
  const int new_w = std::clamp(static_cast<int>(std::lround(frame_width * r)), 1, spec.width);
  const int new_h = std::clamp(static_cast<int>(std::lround(frame_height * r)), 1, spec.height);
  t.scale_x = static_cast<double>(new_w) / frame_width;
  t.scale_y = static_cast<double>(new_h) / frame_height;
  if (spec.resize == ResizeMode::kLetterboxCenter) {
    t.offset_x = (spec.width - new_w) / 2;
    t.offset_y = (spec.height - new_h) / 2;
  }
  return t;
}

float IoU(const Detection& a, const Detection& b) {
  const float iw = std::min(a.x1, b.x1) - std::max(a.x0, b.x0);
  const float ih = std::min(a.y1, b.y1) - std::max(a.y0, b.y0);
  if (iw <= 0 || ih <= 0) return 0.f;
  const float inter = iw * ih;
  const float uni = a.width() * a.height() + b.width() * b.height() - inter;
  return uni > 0 ? inter / uni : 0.f;
}

std::vector<Detection> NonMaximumSuppression(std::vector<Detection> boxes, double iou_threshold,
                                             bool class_agnostic, size_t max_keep) {
  std::stable_sort(boxes.begin(), boxes.end(),
                   [](const Detection& a, const Detection& b) { return a.score > b.score; });
  std::vector<Detection> kept;
  for (const Detection& d : boxes) {
    bool keep = true;
    for (const Detection& k : kept) {
      if (!class_agnostic && k.class_id != d.class_id) continue;
      if (IoU(k, d) > iou_threshold) {
        keep = false;
        break;
      }
    }
    if (keep) {
      kept.push_back(d);
      if (max_keep > 0 && kept.size() >= max_keep) break;
    }
  }
  return kept;
}

namespace {

// Box from input-pixel corners to frame pixels, clipped; false when empty after clipping.
bool ToFrameBox(const InputTransform& t, double x0, double y0, double x1, double y1, Detection* d) {
  d->x0 = static_cast<float>(std::clamp(t.ToFrameX(x0), 0.0, static_cast<double>(t.frame_width)));
  d->y0 = static_cast<float>(std::clamp(t.ToFrameY(y0), 0.0, static_cast<double>(t.frame_height)));
  d->x1 = static_cast<float>(std::clamp(t.ToFrameX(x1), 0.0, static_cast<double>(t.frame_width)));
  d->y1 = static_cast<float>(std::clamp(t.ToFrameY(y1), 0.0, static_cast<double>(t.frame_height)));
  return d->x1 > d->x0 && d->y1 > d->y0;
}

// Rows x cols of a tensor that is [rows, cols] or [1, rows, cols] (or [1, 1, rows, cols]).
bool AsMatrix(const TensorView& t, int* rows, int* cols) {
  std::vector<int> dims;
  for (size_t i = 0; i < t.shape.size(); ++i)
    if (!(t.shape[i] == 1 && i + 2 < t.shape.size())) dims.push_back(t.shape[i]);
  if (dims.size() != 2) return false;
  *rows = dims[0];
  *cols = dims[1];
  return true;
}

Status ShapeError(const TensorView& t, const std::string& expected) {
  return FailedPrecondition("output '" + t.name + "' has shape " + t.ShapeString() + ", expected " + expected);
}

// Scores of one input pixel's classes, laid out NCHW (class planes) or NHWC (interleaved).
class ScoreTensor {
 public:
  ScoreTensor(const TensorView& scores, bool nhwc, int classes, int width, int height)
      : data_(scores.data), nhwc_(nhwc), C_(classes), W_(width), plane_(static_cast<size_t>(width) * height) {}
  float at(int c, int y, int x) const {
    return nhwc_ ? data_[(static_cast<size_t>(y) * W_ + x) * C_ + c]
                 : data_[c * plane_ + static_cast<size_t>(y) * W_ + x];
  }
  const float* plane_row(int c, int y) const { return data_ + c * plane_ + static_cast<size_t>(y) * W_; }

 private:
  const float* data_;
  bool nhwc_;
  int C_, W_;
  size_t plane_;
};

// Decoded rectangle [ix0, ix0 + rw) x [iy0, iy0 + rh) of input pixels: per pixel the best score,
// its class, the softmax denominator and the top-k classes with their probabilities.
struct DecodedRect {
  int ix0 = 0, iy0 = 0, rw = 0, rh = 0;
  std::vector<uint16_t> arg;
  std::vector<float> best, sum;
  std::vector<uint16_t> k_ids;
  std::vector<float> k_probs;
  DecodedRect(int x0, int y0, int w, int h, int topk)
      : ix0(x0),
        iy0(y0),
        rw(w),
        rh(h),
        arg(static_cast<size_t>(w) * h, 0),
        best(static_cast<size_t>(w) * h, -INFINITY),
        sum(static_cast<size_t>(w) * h, 0.f),
        k_ids(topk > 0 ? static_cast<size_t>(w) * h * topk : 0),
        k_probs(k_ids.size()) {}
};

Status CheckScoresShape(const TensorView& scores, const DecoderSpec& spec, int C, int W, int H, int topk) {
  std::vector<int> dims = scores.shape;
  if (dims.size() == 4 && dims[0] == 1) dims.erase(dims.begin());
  const std::string expected = spec.nhwc ? "1x" + std::to_string(H) + "x" + std::to_string(W) + "x" + std::to_string(C)
                                         : "1x" + std::to_string(C) + "x" + std::to_string(H) + "x" + std::to_string(W);
  if (dims.size() != 3) return ShapeError(scores, expected + " (classes x input size)");
  const int c_dim = spec.nhwc ? dims[2] : dims[0];
  const int h_dim = spec.nhwc ? dims[0] : dims[1];
  const int w_dim = spec.nhwc ? dims[1] : dims[2];
  if (c_dim != C || h_dim != H || w_dim != W)
    return ShapeError(scores, expected + " (" + std::to_string(C) + " classes, input " + std::to_string(W) + "x" +
                                  std::to_string(H) + ")");
  SEMSLAM_CHECK_MSG(scores.data != nullptr, "segmentation output '" + scores.name + "' without data");
  if (topk < 0 || topk > C) return InvalidArgument("topk must be in [0, " + std::to_string(C) + "]");
  return Status::Ok();
}

// Argmax and softmax denominators of NCHW scores: channel-outer loops stream through each class
// plane once.
void DecodePlanar(const ScoreTensor& t, const DecoderSpec& spec, int C, DecodedRect* r) {
  const int rw = r->rw, rh = r->rh, ix0 = r->ix0, iy0 = r->iy0;
  for (int c = 0; c < C; ++c)
    for (int y = iy0; y < iy0 + rh; ++y) {
      const float* src = t.plane_row(c, y);
      float* b = r->best.data() + static_cast<size_t>(y - iy0) * rw;
      uint16_t* a = r->arg.data() + static_cast<size_t>(y - iy0) * rw;
      for (int x = 0; x < rw; ++x)
        if (src[ix0 + x] > b[x]) {
          b[x] = src[ix0 + x];
          a[x] = static_cast<uint16_t>(c);
        }
    }
  if (spec.probabilities) return;
  // Softmax denominators, one class plane at a time through OpenCV's vectorised exp (std::exp
  // does not vectorise: it was most of the decode time).
  cv::Mat diff(rh, rw, CV_32F);
  for (int c = 0; c < C; ++c) {
    for (int y = iy0; y < iy0 + rh; ++y) {
      const float* src = t.plane_row(c, y) + ix0;
      const float* b = r->best.data() + static_cast<size_t>(y - iy0) * rw;
      float* d = diff.ptr<float>(y - iy0);
      for (int x = 0; x < rw; ++x) d[x] = src[x] - b[x];
    }
    cv::exp(diff, diff);
    const float* e = diff.ptr<float>(0);
    for (size_t i = 0; i < r->sum.size(); ++i) r->sum[i] += e[i];
  }
}

// Argmax and softmax denominators of NHWC scores, pixel by pixel.
void DecodeInterleaved(const ScoreTensor& t, const DecoderSpec& spec, int C, DecodedRect* r) {
  for (int y = r->iy0; y < r->iy0 + r->rh; ++y)
    for (int x = 0; x < r->rw; ++x) {
      const size_t i = static_cast<size_t>(y - r->iy0) * r->rw + x;
      for (int c = 0; c < C; ++c) {
        const float v = t.at(c, y, r->ix0 + x);
        if (v > r->best[i]) {
          r->best[i] = v;
          r->arg[i] = static_cast<uint16_t>(c);
        }
      }
      if (!spec.probabilities)
        for (int c = 0; c < C; ++c) r->sum[i] += std::exp(t.at(c, y, r->ix0 + x) - r->best[i]);
    }
}

// The topk most probable classes per pixel (ties: lower class id first).
void DecodeTopK(const ScoreTensor& t, const DecoderSpec& spec, int C, int topk, DecodedRect* r) {
  std::vector<std::pair<float, int>> v(C);
  for (int y = r->iy0; y < r->iy0 + r->rh; ++y)
    for (int x = 0; x < r->rw; ++x) {
      const size_t i = static_cast<size_t>(y - r->iy0) * r->rw + x;
      for (int c = 0; c < C; ++c) {
        const float s = t.at(c, y, r->ix0 + x);
        v[c] = {spec.probabilities ? s : std::exp(s - r->best[i]) / r->sum[i], c};
      }
      std::partial_sort(v.begin(), v.begin() + topk, v.end(), [](const auto& a, const auto& b) {
        return a.first > b.first || (a.first == b.first && a.second < b.second);
      });
      for (int k = 0; k < topk; ++k) {
        r->k_ids[i * topk + k] = static_cast<uint16_t>(v[k].second);
        r->k_probs[i * topk + k] = v[k].first;
      }
    }
}

// The decoded rectangle sampled at the frame's pixels (col[x], row[y]: input pixel of each frame
// column / row).
SegmentationOutput ToFrame(const DecodedRect& r, const std::vector<int>& col, const std::vector<int>& row,
                           const DecoderSpec& spec, int topk) {
  const int fw = static_cast<int>(col.size()), fh = static_cast<int>(row.size());
  SegmentationOutput out;
  out.labels = LabelImage(fw, fh);
  out.confidence = ConfidenceImage(fw, fh);
  out.topk = topk;
  if (topk > 0) {
    out.topk_ids = Image<uint16_t>(fw, fh, topk);
    out.topk_probs = Image<float>(fw, fh, topk);
  }
  for (int y = 0; y < fh; ++y) {
    const size_t ri = static_cast<size_t>(row[y] - r.iy0) * r.rw;
    uint16_t* l = out.labels.row(y);
    float* conf = out.confidence.row(y);
    for (int x = 0; x < fw; ++x) {
      const size_t i = ri + (col[x] - r.ix0);
      l[x] = r.arg[i];
      conf[x] = spec.probabilities ? r.best[i] : 1.f / r.sum[i];
      for (int k = 0; k < topk; ++k) {
        out.topk_ids.at(x, y, k) = r.k_ids[i * topk + k];
        out.topk_probs.at(x, y, k) = r.k_probs[i * topk + k];
      }
    }
  }
  return out;
}

}  // namespace

Expected<SegmentationOutput> DecodeSegmentation(const TensorView& scores, const DecoderSpec& spec, size_t num_classes,
                                                const InputTransform& transform, int topk) {
  const int C = static_cast<int>(num_classes);
  const int W = transform.input_width, H = transform.input_height;
  SEMSLAM_RETURN_IF_ERROR(CheckScoresShape(scores, spec, C, W, H, topk));

  const int fw = transform.frame_width, fh = transform.frame_height;
  // Input pixel sampled by each frame column / row (nearest).
  std::vector<int> col(fw), row(fh);
  for (int x = 0; x < fw; ++x)
    col[x] = std::clamp(static_cast<int>(std::floor((x + 0.5) * transform.scale_x + transform.offset_x)), 0, W - 1);
  for (int y = 0; y < fh; ++y)
    row[y] = std::clamp(static_cast<int>(std::floor((y + 0.5) * transform.scale_y + transform.offset_y)), 0, H - 1);
  // Only decode the rectangle of input pixels the frame maps to.
  DecodedRect rect(col.front(), row.front(), col.back() - col.front() + 1, row.back() - row.front() + 1, topk);
  const ScoreTensor tensor(scores, spec.nhwc, C, W, H);
  if (!spec.nhwc) {
    DecodePlanar(tensor, spec, C, &rect);
  } else {
    DecodeInterleaved(tensor, spec, C, &rect);
  }
  if (topk > 0) DecodeTopK(tensor, spec, C, topk, &rect);
  return ToFrame(rect, col, row, spec, topk);
}

Expected<std::vector<Detection>> DecodeYoloxCandidates(const TensorView& output, const DecoderSpec& spec,
                                                       size_t num_classes, const InputTransform& transform) {
  int rows = 0, cols = 0;
  size_t expected_rows = 0;
  for (int s : spec.strides)
    expected_rows += static_cast<size_t>(transform.input_width / s) * (transform.input_height / s);
  const std::string expected = "1x" + std::to_string(expected_rows) + "x" + std::to_string(5 + num_classes) +
                               " (grid cells of strides x (4 box + objectness + classes))";
  if (!AsMatrix(output, &rows, &cols) || static_cast<size_t>(rows) != expected_rows ||
      static_cast<size_t>(cols) != 5 + num_classes)
    return ShapeError(output, expected);
  std::vector<Detection> out;
  size_t r = 0;
  for (int s : spec.strides) {
    const int gw = transform.input_width / s, gh = transform.input_height / s;
    for (int gy = 0; gy < gh; ++gy)
      for (int gx = 0; gx < gw; ++gx, ++r) {
        const float* p = output.data + r * cols;
        int best = 0;
        for (size_t c = 1; c < num_classes; ++c)
          if (p[5 + c] > p[5 + best]) best = static_cast<int>(c);
        const float score = p[4] * p[5 + best];
        if (score < spec.score_threshold) continue;
        const double cx = (p[0] + gx) * s, cy = (p[1] + gy) * s;
        const double w = std::exp(p[2]) * s, h = std::exp(p[3]) * s;
        Detection d;
        d.class_id = best;
        d.score = score;
        d.class_scores.resize(num_classes);
        for (size_t c = 0; c < num_classes; ++c) d.class_scores[c] = p[4] * p[5 + c];
        if (ToFrameBox(transform, cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2, &d)) out.push_back(d);
      }
  }
  return out;
}

Expected<std::vector<Detection>> DecodeDarknetYoloCandidates(const std::vector<TensorView>& outputs,
                                                             const DecoderSpec& spec, size_t num_classes,
                                                             const InputTransform& transform) {
  if (outputs.empty()) return FailedPrecondition("the network has no outputs");
  std::vector<Detection> out;
  for (const TensorView& t : outputs) {
    int rows = 0, cols = 0;
    if (!AsMatrix(t, &rows, &cols) || static_cast<size_t>(cols) != 5 + num_classes)
      return ShapeError(t, "N x " + std::to_string(5 + num_classes) + " (cx, cy, w, h, objectness, " +
                               std::to_string(num_classes) + " class scores)");
    for (int r = 0; r < rows; ++r) {
      const float* p = t.data + static_cast<size_t>(r) * cols;
      int best = 0;
      for (size_t c = 1; c < num_classes; ++c)
        if (p[5 + c] > p[5 + best]) best = static_cast<int>(c);
      const float score = p[5 + best];
      if (score < spec.score_threshold || score <= 0) continue;
      const double cx = p[0] * transform.input_width, cy = p[1] * transform.input_height;
      const double w = p[2] * transform.input_width, h = p[3] * transform.input_height;
      Detection d;
      d.class_id = best;
      d.score = score;
      d.class_scores.resize(num_classes);
      for (size_t c = 0; c < num_classes; ++c) d.class_scores[c] = p[5 + c];
      if (ToFrameBox(transform, cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2, &d)) out.push_back(d);
    }
  }
  return out;
}

Expected<std::vector<Detection>> DecodeNanodetCandidates(const std::vector<TensorView>& outputs,
                                                         const DecoderSpec& spec, size_t num_classes,
                                                         const InputTransform& transform) {
  const int C = static_cast<int>(num_classes);
  const int bins = spec.reg_max + 1;
  if (C == 4 * bins) return FailedPrecondition("NanoDet decoder: class count equals 4*(reg_max+1), outputs ambiguous");
  std::vector<Detection> out;
  std::vector<float> prob(bins);
  for (int s : spec.strides) {
    const int gw = transform.input_width / s, gh = transform.input_height / s;
    const int L = gw * gh;
    const TensorView* cls = nullptr;
    const TensorView* reg = nullptr;
    for (const TensorView& t : outputs) {
      int rows = 0, cols = 0;
      if (!AsMatrix(t, &rows, &cols) || rows != L) continue;
      if (cols == C) cls = &t;
      if (cols == 4 * bins) reg = &t;
    }
    if (cls == nullptr || reg == nullptr) {
      std::string have;
      for (const TensorView& t : outputs) have += (have.empty() ? "" : ", ") + t.ShapeString();
      return FailedPrecondition("NanoDet decoder: for stride " + std::to_string(s) + " expected outputs of shape " +
                                std::to_string(L) + "x" + std::to_string(C) + " (scores) and " + std::to_string(L) +
                                "x" + std::to_string(4 * bins) + " (box distributions); the network has " + have);
    }
    for (int i = 0; i < L; ++i) {
      const float* sc = cls->data + static_cast<size_t>(i) * C;
      int best = 0;
      for (int c = 1; c < C; ++c)
        if (sc[c] > sc[best]) best = c;
      if (sc[best] < spec.score_threshold) continue;
      const float* rg = reg->data + static_cast<size_t>(i) * 4 * bins;
      double dist[4];
      for (int side = 0; side < 4; ++side) {
        const float* b = rg + side * bins;
        const float m = *std::max_element(b, b + bins);
        double sum = 0, expect = 0;
        for (int k = 0; k < bins; ++k) {
          prob[k] = std::exp(b[k] - m);
          sum += prob[k];
        }
        for (int k = 0; k < bins; ++k) expect += prob[k] / sum * k;
        dist[side] = expect * s;
      }
      const double cx = (i % gw) * s + 0.5 * (s - 1), cy = (i / gw) * s + 0.5 * (s - 1);
      Detection d;
      d.class_id = best;
      d.score = sc[best];
      d.class_scores.resize(C);
      for (int c = 0; c < C; ++c) d.class_scores[c] = sc[c];
      if (ToFrameBox(transform, cx - dist[0], cy - dist[1], cx + dist[2], cy + dist[3], &d)) out.push_back(d);
    }
  }
  return out;
}

Expected<std::vector<Detection>> DecodeDetections(const std::vector<TensorView>& outputs, const DecoderSpec& spec,
                                                  size_t num_classes, const InputTransform& transform) {
  Expected<std::vector<Detection>> candidates = std::vector<Detection>{};
  switch (spec.kind) {
    case DecoderKind::kYolox:
      if (outputs.size() != 1)
        return FailedPrecondition("YOLOX decoder expects 1 output, the network has " + std::to_string(outputs.size()));
      candidates = DecodeYoloxCandidates(outputs[0], spec, num_classes, transform);
      break;
    case DecoderKind::kDarknetYolo:
      candidates = DecodeDarknetYoloCandidates(outputs, spec, num_classes, transform);
      break;
    case DecoderKind::kNanodet:
      candidates = DecodeNanodetCandidates(outputs, spec, num_classes, transform);
      break;
    case DecoderKind::kSoftmaxArgmax:
      return FailedPrecondition("softmax_argmax is a segmentation decoder");
  }
  if (!candidates.ok()) return candidates.status();
  return NonMaximumSuppression(std::move(*candidates), spec.nms_threshold, spec.class_agnostic_nms,
                               static_cast<size_t>(spec.max_detections));
}

}  // namespace semslam::segmentation
