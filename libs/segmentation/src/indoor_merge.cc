#include "semslam/segmentation/indoor_merge.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace semslam::segmentation {

Status MergeOptions::Check() const {
  if (!(min_object_confidence >= 0 && min_object_confidence <= 1))
    return InvalidArgument("merge min_object_confidence must be in [0, 1]");
  if (!(structure_confidence >= 0 && structure_confidence <= 1))
    return InvalidArgument("merge structure_confidence must be in [0, 1]");
  return Status::Ok();
}

Expected<LabelImage> MergeIndoor(const LabelImage& model_labels, const std::vector<uint16_t>& indoor_map,
                                 const LabelImage& structure, const MergeOptions& options,
                                 ConfidenceImage* confidence) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  if (indoor_map.empty()) return FailedPrecondition("the model config has no label_map into the indoor label set");
  if (confidence != nullptr && !confidence->empty() &&
      (confidence->width() != model_labels.width() || confidence->height() != model_labels.height()))
    return InvalidArgument("confidence and label images differ in size");
  const int W = model_labels.width(), H = model_labels.height();
  LabelImage out(W, H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const uint16_t m = model_labels.at(x, y);
      const uint16_t mapped = m < indoor_map.size() ? indoor_map[m] : static_cast<uint16_t>(indoor::kOtherObject);
      uint16_t s = indoor::kUnknown;
      if (!structure.empty()) {
        const int sx = std::min(structure.width() - 1, x * structure.width() / W);
        const int sy = std::min(structure.height() - 1, y * structure.height() / H);
        s = structure.at(sx, sy);
      }
      const float c = confidence != nullptr && !confidence->empty() ? confidence->at(x, y) : 1.f;
      uint16_t label = mapped;
      if (s != indoor::kUnknown && (mapped == indoor::kUnknown || c < options.min_object_confidence)) {
        label = s;
        if (confidence != nullptr && !confidence->empty()) confidence->at(x, y) = options.structure_confidence;
      }
      out.at(x, y) = label;
    }
  return out;
}

Status InstanceMaskOptions::Check() const {
  if (!(bin_m > 0)) return InvalidArgument("instance bin_m must be > 0");
  if (!(core_fraction > 0 && core_fraction <= 1)) return InvalidArgument("instance core_fraction must be in (0, 1]");
  if (!(cluster_drop >= 0 && cluster_drop < 1)) return InvalidArgument("instance cluster_drop must be in [0, 1)");
  return Status::Ok();
}

Expected<LabelImage> InstanceMasksFromDepth(const DepthImage& depth, int frame_width, int frame_height,
                                            const std::vector<Detection>& detections,
                                            const InstanceMaskOptions& o) {
  SEMSLAM_RETURN_IF_ERROR(o.Check());
  if (depth.empty()) return InvalidArgument("instance masks need a depth image");
  if (frame_width <= 0 || frame_height <= 0) return InvalidArgument("instance masks: frame size must be positive");
  if (detections.size() > 65535) return InvalidArgument("instance masks: more than 65535 detections");
  const int W = depth.width(), H = depth.height();
  const double sx = static_cast<double>(W) / frame_width, sy = static_cast<double>(H) / frame_height;
  struct Mask {
    size_t index;
    int x0, y0, x1, y1;
    double lo, hi, centre;
  };
  std::vector<Mask> masks;
  for (size_t i = 0; i < detections.size(); ++i) {
    const Detection& d = detections[i];
    Mask m{i, std::clamp(int(std::floor(d.x0 * sx)), 0, W), std::clamp(int(std::floor(d.y0 * sy)), 0, H),
           std::clamp(int(std::ceil(d.x1 * sx)), 0, W), std::clamp(int(std::ceil(d.y1 * sy)), 0, H), 0, 0, 0};
    if (m.x1 <= m.x0 || m.y1 <= m.y0) continue;
    // Depth histogram of the box's central part.
    const double shrink = (1.0 - o.core_fraction) / 2;
    const int cx0 = m.x0 + int((m.x1 - m.x0) * shrink), cx1 = m.x1 - int((m.x1 - m.x0) * shrink);
    const int cy0 = m.y0 + int((m.y1 - m.y0) * shrink), cy1 = m.y1 - int((m.y1 - m.y0) * shrink);
    std::vector<float> values;
    for (int y = cy0; y < cy1; ++y)
      for (int x = cx0; x < cx1; ++x) {
        const float z = depth.at(x, y);
        if (z > 0 && std::isfinite(z)) values.push_back(z);
      }
    if (values.size() < o.min_pixels) continue;
    const auto [mn, mx] = std::minmax_element(values.begin(), values.end());
    const int nb = int((*mx - *mn) / o.bin_m) + 1;
    std::vector<size_t> hist(nb, 0);
    for (float z : values) ++hist[int((z - *mn) / o.bin_m)];
    // Peak (nearest bin on ties), grown while neighbouring bins stay populated.
    const int peak = int(std::max_element(hist.begin(), hist.end()) - hist.begin());
    const size_t floor_count = std::max<size_t>(1, size_t(std::ceil(o.cluster_drop * hist[peak])));
    int lo = peak, hi = peak;
    while (lo > 0 && hist[lo - 1] >= floor_count) --lo;
    while (hi + 1 < nb && hist[hi + 1] >= floor_count) ++hi;
    m.lo = *mn + lo * o.bin_m;
    m.hi = *mn + (hi + 1) * o.bin_m;
    m.centre = *mn + (peak + 0.5) * o.bin_m;
    masks.push_back(m);
  }
  // Far first, so nearer objects overwrite.
  std::sort(masks.begin(), masks.end(), [](const Mask& a, const Mask& b) { return a.centre > b.centre; });
  LabelImage out(W, H);
  for (const Mask& m : masks)
    for (int y = m.y0; y < m.y1; ++y)
      for (int x = m.x0; x < m.x1; ++x) {
        const float z = depth.at(x, y);
        if (z >= m.lo && z < m.hi) out.at(x, y) = static_cast<uint16_t>(m.index + 1);
      }
  return out;
}

namespace {

// Detections painted into `out` (labels and scores): instance masks, or whole boxes (ascending
// score, so the higher score wins).
Status PaintDetections(const std::vector<Detection>& dets, const std::vector<uint16_t>& indoor_map,
                       const LabelImage& instances, int frame_width, int frame_height, DetectionLabels* out) {
  for (const Detection& d : dets)
    if (d.class_id < 0 || static_cast<size_t>(d.class_id) >= indoor_map.size())
      return InvalidArgument("detection class id " + std::to_string(d.class_id) + " is outside the label map (" +
                             std::to_string(indoor_map.size()) + " classes)");
  const int W = out->labels.width(), H = out->labels.height();
  if (!instances.empty()) {
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const uint16_t k = instances.at(x, y);
        if (k == 0) continue;
        if (k > dets.size())
          return InvalidArgument("instance id " + std::to_string(k) + " has no detection (" +
                                 std::to_string(dets.size()) + " detections)");
        out->labels.at(x, y) = indoor_map[dets[k - 1].class_id];
        out->confidence.at(x, y) = dets[k - 1].score;
      }
    return Status::Ok();
  }
  std::vector<size_t> order(dets.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return dets[a].score < dets[b].score; });
  const double sx = static_cast<double>(W) / frame_width, sy = static_cast<double>(H) / frame_height;
  for (size_t i : order) {
    const Detection& d = dets[i];
    const int x0 = std::clamp(int(std::floor(d.x0 * sx)), 0, W), x1 = std::clamp(int(std::ceil(d.x1 * sx)), 0, W);
    const int y0 = std::clamp(int(std::floor(d.y0 * sy)), 0, H), y1 = std::clamp(int(std::ceil(d.y1 * sy)), 0, H);
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        out->labels.at(x, y) = indoor_map[d.class_id];
        out->confidence.at(x, y) = d.score;
      }
  }
  return Status::Ok();
}

}  // namespace

Expected<DetectionLabels> RasterizeDetections(const std::vector<Detection>& detections,
                                              const std::vector<uint16_t>& indoor_map, const LabelImage& instances,
                                              int frame_width, int frame_height, const LabelImage& structure,
                                              const MergeOptions& options) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  if (indoor_map.empty()) return FailedPrecondition("the model config has no label_map into the indoor label set");
  if (instances.empty() && (frame_width <= 0 || frame_height <= 0))
    return InvalidArgument("detection labels: frame size must be positive");
  const int W = instances.empty() ? frame_width : instances.width();
  const int H = instances.empty() ? frame_height : instances.height();
  DetectionLabels out{LabelImage(W, H, 1, indoor::kUnknown), ConfidenceImage(W, H, 1, 0.0f)};
  SEMSLAM_RETURN_IF_ERROR(PaintDetections(detections, indoor_map, instances, frame_width, frame_height, &out));
  if (structure.empty()) return out;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const int sx = std::min(structure.width() - 1, x * structure.width() / W);
      const int sy = std::min(structure.height() - 1, y * structure.height() / H);
      const uint16_t s = structure.at(sx, sy);
      if (s == indoor::kUnknown) continue;
      if (out.labels.at(x, y) != indoor::kUnknown && out.confidence.at(x, y) >= options.min_object_confidence)
        continue;
      out.labels.at(x, y) = s;
      out.confidence.at(x, y) = options.structure_confidence;
    }
  return out;
}

ColorImage DetectionOverlay(const ColorImage& rgb, const LabelImage& labels, const LabelSet& label_set,
                            const std::vector<Detection>& detections, const std::vector<std::string>& names,
                            const LabelSet& class_colors) {
  ColorImage out = ColorOverlay(rgb, labels, label_set);
  if (out.empty()) return out;
  cv::Mat img(out.height(), out.width(), CV_8UC3, out.data());  // RGB: colours are given as RGB too
  const double font_scale = 0.45 * std::max(1.0, out.width() / 640.0);
  const int thickness = std::max(1, static_cast<int>(std::lround(font_scale * 2)));
  for (const Detection& d : detections) {
    const auto c = class_colors.Color(static_cast<uint16_t>(d.class_id));
    const cv::Scalar colour(c[0], c[1], c[2]);
    const cv::Point p0(static_cast<int>(d.x0), static_cast<int>(d.y0)), p1(static_cast<int>(d.x1), static_cast<int>(d.y1));
    cv::rectangle(img, p0, p1, colour, 2);
    const std::string name =
        d.class_id >= 0 && static_cast<size_t>(d.class_id) < names.size() ? names[d.class_id] : std::to_string(d.class_id);
    char score[16];
    std::snprintf(score, sizeof(score), " %.2f", d.score);
    const std::string text = name + score;
    int baseline = 0;
    const cv::Size ts = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, font_scale, thickness, &baseline);
    const int tag_h = ts.height + baseline + 4;
    const int top = p0.y - tag_h >= 0 ? p0.y - tag_h : p0.y;  // above the box, else inside it
    cv::rectangle(img, cv::Point(p0.x, top), cv::Point(p0.x + ts.width + 4, top + tag_h), colour, cv::FILLED);
    const double lum = 0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2];
    const cv::Scalar ink = lum > 140 ? cv::Scalar(0, 0, 0) : cv::Scalar(255, 255, 255);
    cv::putText(img, text, cv::Point(p0.x + 2, top + ts.height + 2), cv::FONT_HERSHEY_SIMPLEX, font_scale, ink,
                thickness, cv::LINE_AA);
  }
  return out;
}

ColorImage ColorOverlay(const ColorImage& rgb, const LabelImage& labels, const LabelSet& label_set, bool skip_zero) {
  ColorImage out = rgb;
  if (rgb.empty() || labels.empty()) return out;
  for (int y = 0; y < rgb.height(); ++y)
    for (int x = 0; x < rgb.width(); ++x) {
      const int lx = std::min(labels.width() - 1, x * labels.width() / rgb.width());
      const int ly = std::min(labels.height() - 1, y * labels.height() / rgb.height());
      const uint16_t l = labels.at(lx, ly);
      if (skip_zero && l == 0) continue;
      const auto c = label_set.Color(l);
      for (int k = 0; k < 3; ++k) out.at(x, y, k) = static_cast<uint8_t>((rgb.at(x, y, k) + c[k] + 1) / 2);
    }
  return out;
}

}  // namespace semslam::segmentation
