// The segmentation-folder codec (segmentation_folder.h). Image encoding goes through image_io
// (OpenCV imgcodecs), JSON through nlohmann_json; neither reaches the header.
#include "semslam/io/segmentation_folder.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <system_error>

#include <nlohmann/json.hpp>

#include "semslam/core/check.h"
#include "semslam/core/file_util.h"
#include "semslam/io/image_io.h"

namespace semslam::io {
namespace fs = std::filesystem;

namespace {

constexpr int kManifestVersion = 1;

bool IsDirectory(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

bool IsFile(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

std::string SizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

Status CheckSize(const fs::path& path, const std::string& kind, int w, int h, int want_w, int want_h,
                 const std::string& what) {
  if (want_w <= 0 || want_h <= 0 || (w == want_w && h == want_h)) return Status::Ok();
  return InvalidArgument(path.string() + ": " + kind + " is " + SizeText(w, h) + " but " +
                         (what.empty() ? std::string("the frame") : what) + " is " + SizeText(want_w, want_h));
}

// K planes of `planes` (W x H x K) stacked vertically into one W x (K*H) image.
template <typename T, typename F>
LabelImage Stack(const Image<T>& planes, F encode) {
  const int W = planes.width(), H = planes.height(), K = planes.channels();
  LabelImage out(W, H * K);
  for (int k = 0; k < K; ++k)
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) out.at(x, k * H + y) = encode(planes.at(x, y, k));
  return out;
}

// ---- manifest ----

nlohmann::json ManifestToJson(const SegmentationManifest& m) {
  nlohmann::json j;
  j["format_version"] = kManifestVersion;
  j["model"] = m.model;
  j["task"] = m.task;
  j["indoor_ids"] = m.indoor_ids;
  j["topk"] = m.topk;
  j["topk_ids"] = m.topk > 0 ? (m.indoor_ids ? "model" : "labels") : "none";
  j["confidence"] = m.confidence;
  j["instances"] = m.instances;
  if (m.task == "detection") j["labels"] = m.labels;  // a segmentation always has labels/
  return j;
}

Expected<SegmentationManifest> ParseManifest(const fs::path& path) {
  SEMSLAM_ASSIGN_OR_RETURN(std::string text, ReadFileToString(path));
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object())
    return InvalidArgument(path.string() + ": not a JSON object (expected the segmentation folder manifest)");
  SegmentationManifest m;
  auto field = [&](const char* key, auto* value, bool (nlohmann::json::*is_type)() const noexcept) -> Status {
    if (!j.contains(key)) return InvalidArgument(path.string() + ": missing '" + key + "'");
    if (!(j[key].*is_type)()) return InvalidArgument(path.string() + ": '" + key + "' has the wrong type");
    *value = j[key].get<std::remove_pointer_t<decltype(value)>>();
    return Status::Ok();
  };
  int version = 0;
  SEMSLAM_RETURN_IF_ERROR(field("format_version", &version, &nlohmann::json::is_number_integer));
  if (version != kManifestVersion)
    return InvalidArgument(path.string() + ": format_version " + std::to_string(version) + " is not supported (expected " +
                           std::to_string(kManifestVersion) + ")");
  SEMSLAM_RETURN_IF_ERROR(field("model", &m.model, &nlohmann::json::is_string));
  SEMSLAM_RETURN_IF_ERROR(field("task", &m.task, &nlohmann::json::is_string));
  SEMSLAM_RETURN_IF_ERROR(field("indoor_ids", &m.indoor_ids, &nlohmann::json::is_boolean));
  SEMSLAM_RETURN_IF_ERROR(field("topk", &m.topk, &nlohmann::json::is_number_integer));
  SEMSLAM_RETURN_IF_ERROR(field("confidence", &m.confidence, &nlohmann::json::is_boolean));
  SEMSLAM_RETURN_IF_ERROR(field("instances", &m.instances, &nlohmann::json::is_boolean));
  if (j.contains("labels")) SEMSLAM_RETURN_IF_ERROR(field("labels", &m.labels, &nlohmann::json::is_boolean));
  if (Status s = m.Check(); !s.ok()) return InvalidArgument(path.string() + ": " + s.message());
  return m;
}

bool SameLabelSet(const LabelSet& a, const LabelSet& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (a.labels()[i].id != b.labels()[i].id || a.labels()[i].name != b.labels()[i].name) return false;
  return true;
}

// ---- detections.json ----

nlohmann::json DetectionsToJson(const SegmentationDetections& d) {
  nlohmann::json j = nlohmann::json::object();
  j["model"] = d.model;
  j["classes"] = d.classes;
  if (!d.indoor_ids.empty()) j["indoor_ids"] = d.indoor_ids;
  j["box_format"] = d.box_format;
  j["frames"] = nlohmann::json::object();
  for (const SegmentationFrameDetections& f : d.frames) {
    nlohmann::json list = nlohmann::json::array();
    for (const SegmentationDetection& det : f.detections) {
      nlohmann::json e;
      e["class_id"] = det.class_id;
      e["class"] = det.class_name;
      if (det.indoor_id) e["indoor_id"] = *det.indoor_id;
      e["score"] = det.score;
      e["box"] = {det.box[0], det.box[1], det.box[2], det.box[3]};
      e["instance"] = det.instance;
      if (det.crf_class_id) {
        e["crf_class_id"] = *det.crf_class_id;
        e["crf_class"] = det.crf_class_name;
        e["crf_probability"] = det.crf_probability;
      }
      list.push_back(e);
    }
    j["frames"][f.key] = {{"name", f.name}, {"detections", list}};
    if (f.t_ns) j["frames"][f.key]["t_ns"] = *f.t_ns;
  }
  return j;
}

Expected<SegmentationDetections> DetectionsFromJson(const nlohmann::json& j, const fs::path& path) {
  SegmentationDetections d;
  try {
    d.model = j.at("model").get<std::string>();
    d.classes = j.at("classes").get<std::vector<std::string>>();
    if (j.contains("indoor_ids")) d.indoor_ids = j["indoor_ids"].get<std::vector<int>>();
    d.box_format = j.at("box_format").get<std::string>();
    for (const auto& [key, f] : j.at("frames").items()) {
      SegmentationFrameDetections fd;
      fd.key = key;
      fd.name = f.at("name").get<std::string>();
      if (f.contains("t_ns")) fd.t_ns = f["t_ns"].get<int64_t>();
      for (const auto& e : f.at("detections")) {
        SegmentationDetection det;
        det.class_id = e.at("class_id").get<int>();
        det.class_name = e.at("class").get<std::string>();
        if (e.contains("indoor_id")) det.indoor_id = e["indoor_id"].get<int>();
        det.score = e.at("score").get<double>();
        const auto box = e.at("box").get<std::vector<double>>();
        if (box.size() != 4) return InvalidArgument(path.string() + ": frame '" + key + "': a box needs 4 numbers");
        std::copy(box.begin(), box.end(), det.box);
        det.instance = e.at("instance").get<int64_t>();
        if (e.contains("crf_class_id")) {
          det.crf_class_id = e["crf_class_id"].get<int>();
          det.crf_class_name = e.at("crf_class").get<std::string>();
          det.crf_probability = e.at("crf_probability").get<double>();
        }
        fd.detections.push_back(std::move(det));
      }
      d.frames.push_back(std::move(fd));
    }
  } catch (const nlohmann::json::exception& e) {
    return InvalidArgument(path.string() + ": not a segment detections file (" + e.what() + ")");
  }
  return d;
}

}  // namespace

Status SegmentationManifest::Check() const {
  if (task != "segmentation" && task != "detection")
    return InvalidArgument("task must be segmentation or detection, got '" + task + "'");
  if (topk < 0) return InvalidArgument("topk must be >= 0, got " + std::to_string(topk));
  return Status::Ok();
}

uint16_t EncodeProbability(float p) { return static_cast<uint16_t>(std::lround(std::clamp(p, 0.f, 1.f) * 65535.f)); }

float DecodeProbability(uint16_t v) { return v / 65535.0f; }

// ---- writer ----

Expected<SegmentationFolderWriter> SegmentationFolderWriter::Create(const fs::path& root,
                                                                    const SegmentationManifest& manifest,
                                                                    const LabelSet& label_set) {
  SEMSLAM_RETURN_IF_ERROR(manifest.Check());
  SegmentationFolderWriter w;
  w.root_ = root;
  w.manifest_ = manifest;
  SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(root));
  if (manifest.has_labels()) {
    SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(root / "labels"));
    if (manifest.confidence) SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(root / "confidence"));
    if (manifest.topk > 0) SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(root / "topk"));
    SEMSLAM_RETURN_IF_ERROR(label_set.WriteCsv(root / "labels.csv"));
  }
  if (manifest.instances) SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(root / "instances"));
  SEMSLAM_RETURN_IF_ERROR(AtomicWriteString(root / kSegmentationManifestFile, ManifestToJson(manifest).dump(1) + "\n"));
  return w;
}

Status SegmentationFolderWriter::WriteLabels(const std::string& frame, const LabelImage& labels) const {
  return WriteLabelPng(root_ / "labels" / (frame + ".png"), labels);
}

Status SegmentationFolderWriter::WriteConfidence(const std::string& frame, const ConfidenceImage& confidence) const {
  SEMSLAM_CHECK_MSG(manifest_.confidence, "the manifest announces no confidence/");
  return WriteLabelPng(root_ / "confidence" / (frame + ".png"), Stack(confidence, EncodeProbability));
}

Status SegmentationFolderWriter::WriteTopk(const std::string& frame, const Image<uint16_t>& ids,
                                           const Image<float>& probs) const {
  SEMSLAM_CHECK_EQ(ids.channels(), manifest_.topk);
  SEMSLAM_CHECK(probs.width() == ids.width() && probs.height() == ids.height() && probs.channels() == ids.channels());
  SEMSLAM_RETURN_IF_ERROR(
      WriteLabelPng(root_ / "topk" / (frame + ".ids.png"), Stack(ids, [](uint16_t v) { return v; })));
  return WriteLabelPng(root_ / "topk" / (frame + ".probs.png"), Stack(probs, EncodeProbability));
}

Status SegmentationFolderWriter::WriteInstances(const std::string& frame, const LabelImage& instances) const {
  SEMSLAM_CHECK_MSG(manifest_.instances, "the manifest announces no instances/");
  return WriteLabelPng(root_ / "instances" / (frame + ".png"), instances);
}

Status SegmentationFolderWriter::WriteDetections(const SegmentationDetections& detections) const {
  return AtomicWriteString(root_ / "detections.json", DetectionsToJson(detections).dump(1) + "\n");
}

// ---- reader ----

Expected<SegmentationFolderReader> SegmentationFolderReader::Open(const fs::path& root) {
  if (!IsDirectory(root)) return NotFound(root.string() + ": segmentation folder does not exist");
  SegmentationFolderReader r;
  r.root_ = root;
  if (IsFile(r.manifest_path())) {
    SEMSLAM_ASSIGN_OR_RETURN(r.manifest_, ParseManifest(r.manifest_path()));
    r.has_manifest_ = true;
    return r;
  }
  // No manifest: what the files say.
  SegmentationManifest& m = r.manifest_;
  m.task = IsFile(r.DetectionsPath()) && !r.has_labels() ? "detection" : "segmentation";
  m.confidence = r.has_confidence();
  m.instances = IsDirectory(root / "instances");
  m.labels = r.has_labels();
  std::optional<LabelSet> labels;
  if (r.has_label_set()) {
    SEMSLAM_ASSIGN_OR_RETURN(labels, r.ReadLabelSet());
  }
  const bool indoor_set = labels && SameLabelSet(*labels, IndoorLabelSet());
  m.indoor_ids = indoor_set;
  if (!r.has_topk() || !r.has_labels()) return r;
  // The first frame (by name) with top-k images and labels: K, and whether plane 0 is labels/.
  std::set<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(root / "topk", ec)) {
    const std::string n = e.path().filename().string();
    const std::string suffix = ".ids.png";
    if (n.size() > suffix.size() && n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0)
      names.insert(n.substr(0, n.size() - suffix.size()));
  }
  m.indoor_ids = false;  // without evidence: top-k ids are labels.csv's ids
  for (const std::string& name : names) {
    if (!r.HasLabelsFor(name)) continue;
    auto lab = r.ReadLabels(name);
    if (!lab.ok()) break;
    auto topk = r.ReadTopk(name, lab->width(), lab->height());
    if (!topk.ok()) break;  // reported when the consumer reads the frame
    m.topk = topk->k();
    size_t labelled = 0, differ = 0;
    for (int y = 0; y < lab->height(); ++y)
      for (int x = 0; x < lab->width(); ++x) {
        const uint16_t a = lab->at(x, y), b = topk->ids.at(x, y, 0);
        if (a == 0 && b == 0) continue;
        ++labelled;
        differ += a != b;
      }
    m.indoor_ids = indoor_set && 2 * differ > labelled;
    break;
  }
  return r;
}

bool SegmentationFolderReader::has_labels() const { return IsDirectory(root_ / "labels"); }
bool SegmentationFolderReader::has_confidence() const { return IsDirectory(root_ / "confidence"); }
bool SegmentationFolderReader::has_topk() const { return IsDirectory(root_ / "topk"); }
bool SegmentationFolderReader::has_label_set() const { return IsFile(root_ / "labels.csv"); }

Expected<LabelSet> SegmentationFolderReader::ReadLabelSet() const {
  const fs::path p = root_ / "labels.csv";
  if (!IsFile(p)) return NotFound(p.string() + ": no label set in the segmentation folder");
  return LabelSet::ReadCsv(p);
}

fs::path SegmentationFolderReader::LabelsPath(const std::string& frame) const {
  return root_ / "labels" / (frame + ".png");
}
fs::path SegmentationFolderReader::ConfidencePath(const std::string& frame) const {
  return root_ / "confidence" / (frame + ".png");
}
fs::path SegmentationFolderReader::TopkIdsPath(const std::string& frame) const {
  return root_ / "topk" / (frame + ".ids.png");
}
fs::path SegmentationFolderReader::TopkProbsPath(const std::string& frame) const {
  return root_ / "topk" / (frame + ".probs.png");
}
fs::path SegmentationFolderReader::InstancesPath(const std::string& frame) const {
  return root_ / "instances" / (frame + ".png");
}
bool SegmentationFolderReader::HasLabelsFor(const std::string& frame) const {
  std::error_code ec;
  return fs::exists(LabelsPath(frame), ec);
}

Expected<LabelImage> SegmentationFolderReader::ReadLabels(const std::string& frame, int width, int height,
                                                          const std::string& what) const {
  const fs::path p = LabelsPath(frame);
  SEMSLAM_ASSIGN_OR_RETURN(LabelImage labels, ReadLabelPng(p));
  SEMSLAM_RETURN_IF_ERROR(CheckSize(p, "label image", labels.width(), labels.height(), width, height, what));
  return labels;
}

Expected<ConfidenceImage> SegmentationFolderReader::ReadConfidence(const std::string& frame, int width, int height,
                                                                   const std::string& what) const {
  const fs::path p = ConfidencePath(frame);
  SEMSLAM_ASSIGN_OR_RETURN(LabelImage raw, ReadLabelPng(p));
  SEMSLAM_RETURN_IF_ERROR(CheckSize(p, "confidence image", raw.width(), raw.height(), width, height, what));
  ConfidenceImage out(raw.width(), raw.height(), 1, 0.0f);
  for (size_t k = 0; k < raw.num_pixels(); ++k) out.data()[k] = DecodeProbability(raw.data()[k]);
  return out;
}

Expected<LabelImage> SegmentationFolderReader::ReadInstances(const std::string& frame, int width, int height,
                                                             const std::string& what) const {
  const fs::path p = InstancesPath(frame);
  SEMSLAM_ASSIGN_OR_RETURN(LabelImage inst, ReadLabelPng(p));
  SEMSLAM_RETURN_IF_ERROR(CheckSize(p, "instance image", inst.width(), inst.height(), width, height, what));
  return inst;
}

Expected<TopkImages> SegmentationFolderReader::ReadTopk(const std::string& frame, int w, int h,
                                                        const std::string& what) const {
  SEMSLAM_CHECK(w > 0 && h > 0);
  const fs::path ids_path = TopkIdsPath(frame), probs_path = TopkProbsPath(frame);
  SEMSLAM_ASSIGN_OR_RETURN(LabelImage ids, ReadLabelPng(ids_path));
  SEMSLAM_ASSIGN_OR_RETURN(LabelImage probs, ReadLabelPng(probs_path));
  const std::string of = what.empty() ? "the frame" : what;
  const int want_k = manifest_.topk;
  if (ids.width() != w || ids.height() % h != 0 || ids.height() / h < 1 ||
      (has_manifest_ && want_k > 0 && ids.height() != want_k * h))
    return InvalidArgument(ids_path.string() + ": top-k id image is " + SizeText(ids.width(), ids.height()) + " but " +
                           of + " is " + SizeText(w, h) + " (expected " + std::to_string(w) + " x " +
                           (has_manifest_ && want_k > 0 ? std::to_string(want_k) : std::string("K")) + "*" +
                           std::to_string(h) + ": K planes stacked vertically)");
  if (probs.width() != ids.width() || probs.height() != ids.height())
    return InvalidArgument(probs_path.string() + ": top-k probability image is " +
                           SizeText(probs.width(), probs.height()) + " but its id image " + ids_path.string() +
                           " is " + SizeText(ids.width(), ids.height()));
  const int k = ids.height() / h;
  TopkImages out;
  out.ids = Image<uint16_t>(w, h, k);
  out.probs = Image<float>(w, h, k);
  for (int j = 0; j < k; ++j)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        out.ids.at(x, y, j) = ids.at(x, j * h + y);
        out.probs.at(x, y, j) = DecodeProbability(probs.at(x, j * h + y));
      }
  return out;
}

Expected<SegmentationDetections> SegmentationFolderReader::ReadDetections() const {
  const fs::path p = DetectionsPath();
  SEMSLAM_ASSIGN_OR_RETURN(std::string text, ReadFileToString(p));
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return InvalidArgument(p.string() + ": not valid JSON");
  return DetectionsFromJson(j, p);
}

}  // namespace semslam::io
