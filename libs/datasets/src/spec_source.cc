#include "spec_source.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "semslam/core/file_util.h"
#include "semslam/core/logging.h"
#include "semslam/io/image_io.h"

namespace semslam::datasets {
namespace internal {
namespace fs = std::filesystem;

namespace {

// The one depth check of every frame read (every tool's, `dataset info`'s samples, Finalize's):
// a 16-bit single-channel PNG of the dataset's depth size, else an error naming the file and
// what was expected ("depth/000012.png: 8-bit image, expected 16-bit depth (CV_16U) of
// 640x480"); corrupt and truncated files are errors naming the file (io's container checks).
// A .pfm depth file holds float metres (the depth_units_per_metre of the 16-bit PNGs does not apply).
bool IsPfmDepthFile(const fs::path& path) { return LowerCase(path.extension().string()) == ".pfm"; }

Expected<DepthImage> ReadFrameDepth(const fs::path& path, const SourceSpec& spec) {
  if (IsPfmDepthFile(path)) return io::ReadDepthPfm(path, spec.depth_width, spec.depth_height);
  SEMSLAM_ASSIGN_OR_RETURN(RawDepthImage raw, io::ReadRawDepthPng(path, spec.depth_width, spec.depth_height));
  return DepthFromRaw(raw, spec.depth_units_per_metre, spec.invalid_raw);
}

// The same check from the file's header alone (no decoding): `dataset info`'s scan of every file.
Status CheckFrameDepthFile(const fs::path& path, const SourceSpec& spec) {
  SEMSLAM_ASSIGN_OR_RETURN(io::ImageFileInfo info, io::InspectImageFile(path));
  return io::CheckDepthFormat(path, info, spec.depth_width, spec.depth_height);
}

Status SizeMismatch(const fs::path& p, int iw, int ih, int w, int h) {
  return FailedPrecondition(p.string() + ": image is " + std::to_string(iw) + "x" + std::to_string(ih) +
                            ", expected " + std::to_string(w) + "x" + std::to_string(h) +
                            " like the rest of the dataset");
}

std::string JoinPaths(const std::vector<fs::path>& paths, size_t max_n);

// Findings over many files: per diagnostic code, the first message and every file.
class FileFindings {
 public:
  void Add(const Status& s, const fs::path& file) {
    auto& f = by_code_[FrameFileProblemCode(s)];
    if (f.files.empty()) f.first = s.message();
    f.files.push_back(file);
  }
  // One error per code: the first file's message, and how many files (the first few named).
  std::vector<Diagnostic> Report() const {
    std::vector<Diagnostic> out;
    for (const auto& [code, f] : by_code_)
      out.push_back({Severity::kError, code,
                     f.first + (f.files.size() > 1 ? " (" + std::to_string(f.files.size()) +
                                                         " files in all: " + JoinPaths(f.files, 3) + ")"
                                                   : std::string())});
    return out;
  }

 private:
  struct Kind {
    std::string first;
    std::vector<fs::path> files;
  };
  std::map<std::string, Kind> by_code_;
};

class SpecSource final : public FrameSource {
 public:
  SpecSource(SourceSpec spec, std::vector<std::optional<Rigid3d>> frame_gt, std::vector<size_t> imu_begin)
      : spec_(std::move(spec)), frame_gt_(std::move(frame_gt)), imu_begin_(std::move(imu_begin)) {
    for (const auto& d : spec_.diagnostics) AddDiagnostic(d.severity, d.code, d.message);
    SetSkippedFrames(spec_.skipped);
  }

  std::string layout() const override { return spec_.layout; }
  fs::path root() const override { return spec_.root; }
  size_t size() const override { return spec_.frames.size(); }
  int64_t stamp(size_t i) const override { return spec_.frames.at(i).t_ns; }
  std::string frame_name(size_t i) const override { return spec_.frames.at(i).name; }
  const Camera& camera() const override { return spec_.camera; }
  bool has_depth() const override { return spec_.has_depth; }
  bool depth_registered_to_color() const override { return spec_.depth_registered; }
  double depth_units_per_metre() const override { return spec_.depth_units_per_metre; }
  bool depth_noise_free() const override { return spec_.depth_noise_free; }
  const std::optional<Trajectory>& ground_truth() const override { return spec_.gt; }
  const ImuSamples& imu() const override { return spec_.imu; }
  std::optional<Rigid3d> imu_from_cam() const override { return spec_.imu_from_cam; }
  bool imu_has_gyro() const override { return !spec_.imu.empty() && spec_.imu_has_gyro; }
  std::optional<ImuNoise> imu_noise() const override { return spec_.imu_noise; }
  double imu_time_offset_s() const override { return spec_.imu_time_offset_s; }
  std::optional<Eigen::Vector3d> gravity_world() const override { return spec_.gravity_world; }

  Expected<RgbdFrame> Read(size_t i, const ReadOptions& options) const override {
    if (i >= spec_.frames.size())
      return InvalidArgument("frame index " + std::to_string(i) + " out of range (the dataset at " +
                             spec_.root.string() + " has " + std::to_string(spec_.frames.size()) + " frames)");
    const FrameRecord& r = spec_.frames[i];
    RgbdFrame f;
    f.index = i;
    f.t_ns = r.t_ns;
    f.name = r.name;
    f.camera = spec_.camera;
    f.gt_world_from_cam = frame_gt_[i];
    const int w = spec_.camera.width, h = spec_.camera.height;
    auto check_size = [&](int iw, int ih, const fs::path& p) -> Status {
      return iw != w || ih != h ? SizeMismatch(p, iw, ih, w, h) : Status::Ok();
    };
    if (!r.color.empty() && (options.color || options.gray)) {
      SEMSLAM_ASSIGN_OR_RETURN(ColorImage c, io::ReadColorImage(r.color));
      SEMSLAM_RETURN_IF_ERROR(check_size(c.width(), c.height(), r.color));
      if (options.gray) f.gray = ToGray(c);
      if (options.color) f.color = std::move(c);
    }
    if (!r.gray.empty()) {
      SEMSLAM_ASSIGN_OR_RETURN(f.gray, io::ReadGrayImage(r.gray));
      SEMSLAM_RETURN_IF_ERROR(check_size(f.gray.width(), f.gray.height(), r.gray));
    }
    if (options.depth && !r.depth.empty()) {
      SEMSLAM_ASSIGN_OR_RETURN(f.depth, ReadFrameDepth(r.depth, spec_));
    }
    if (options.imu && !spec_.imu.empty()) {
      f.imu.assign(spec_.imu.begin() + imu_begin_[i], spec_.imu.begin() + imu_begin_[i + 1]);
    }
    return f;
  }

  std::vector<Diagnostic> VerifyFrameFiles() const override {
    FileFindings found;
    const int w = spec_.camera.width, h = spec_.camera.height;
    for (const FrameRecord& r : spec_.frames) {
      std::error_code ec;
      for (const fs::path* p : {&r.color, &r.gray}) {
        if (p->empty() || !fs::is_regular_file(*p, ec)) continue;  // missing files: reported at open
        auto info = io::InspectImageFile(*p);
        if (!info.ok()) {
          found.Add(info.status(), *p);
        } else if (info->width > 0 && w > 0 && (info->width != w || info->height != h)) {
          found.Add(SizeMismatch(*p, info->width, info->height, w, h), *p);
        }
      }
      if (spec_.has_depth && !r.depth.empty() && fs::is_regular_file(r.depth, ec)) {
        if (Status st = CheckFrameDepthFile(r.depth, spec_); !st.ok()) found.Add(st, r.depth);
      }
    }
    return found.Report();
  }

 private:
  SourceSpec spec_;
  std::vector<std::optional<Rigid3d>> frame_gt_;
  std::vector<size_t> imu_begin_;  // frames + 1 entries
};

std::string JoinPaths(const std::vector<fs::path>& paths, size_t max_n) {
  std::string s;
  for (size_t i = 0; i < paths.size() && i < max_n; ++i) s += (i ? ", " : "") + paths[i].string();
  if (paths.size() > max_n) s += ", ... (" + std::to_string(paths.size()) + " in all)";
  return s;
}

// gravity-direction.txt ("gx gy gz", world frame of the ground truth) in the dataset folder or
// its parent (7-Scenes keeps one per scene above the seq-XX folders). A file that holds no finite,
// non-zero vector is reported and ignored.
void ReadGravityDirectionFile(SourceSpec* spec) {
  for (const fs::path& p : {spec->root / "gravity-direction.txt", spec->root.parent_path() / "gravity-direction.txt"}) {
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) continue;
    std::ifstream f(p);
    Eigen::Vector3d g;
    if (f && (f >> g[0] >> g[1] >> g[2]) && g.allFinite() && g.norm() > 1e-9) {
      spec->gravity_world = g;
      return;
    }
    spec->Add(Severity::kWarning, "unreadable_file", p.string() + ": expected three numbers (a non-zero gravity direction)");
  }
}

std::optional<Rigid3d> GtAt(const Trajectory& gt, int64_t t, const OpenOptions& o) {
  return gt.PoseAt(t, PoseLookup::Interpolated(SecondsToNs(o.max_gt_gap_s), SecondsToNs(o.max_time_diff_s)));
}

// Finalize's phases, in order. Each adds its findings to spec's diagnostics.

// 1. Frames sorted by stamp (with their own per-frame GT when the reader gave one); duplicate
// stamps and an empty frame list are errors.
void SortFrames(SourceSpec* spec) {
  if (spec->frame_gt.size() == spec->frames.size() && !spec->frames.empty()) {
    std::vector<size_t> order(spec->frames.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return spec->frames[a].t_ns < spec->frames[b].t_ns; });
    std::vector<FrameRecord> f;
    std::vector<std::optional<Rigid3d>> g;
    for (size_t k : order) {
      f.push_back(spec->frames[k]);
      g.push_back(spec->frame_gt[k]);
    }
    spec->frames = std::move(f);
    spec->frame_gt = std::move(g);
  } else {
    spec->frame_gt.clear();
    std::stable_sort(spec->frames.begin(), spec->frames.end(),
                     [](const FrameRecord& a, const FrameRecord& b) { return a.t_ns < b.t_ns; });
  }
  for (size_t i = 1; i < spec->frames.size(); ++i) {
    if (spec->frames[i].t_ns == spec->frames[i - 1].t_ns) {
      spec->Add(Severity::kError, "duplicate_stamps",
               spec->root.string() + ": frames '" + spec->frames[i - 1].name + "' and '" + spec->frames[i].name +
                   "' have the same stamp " + FormatNsAsSeconds(spec->frames[i].t_ns) + " s");
      break;
    }
  }
  if (spec->frames.empty()) {
    spec->Add(Severity::kError, "no_frames", spec->root.string() + ": no frames found for layout " + spec->layout);
  }
}

// 1b. OpenOptions::skip_bad_frames: the first problem of each frame's files (missing, failing its
// container check, of the wrong size or type), or "" when its files pass. The reference sizes are
// the calibration's (else the size most colour headers share) and, for depth not registered to
// colour, the size most depth headers share.
std::pair<int, int> SkipCommonSize(const std::vector<std::pair<int, int>>& sizes) {
  std::map<std::pair<int, int>, size_t> count;
  std::pair<int, int> best{0, 0};
  size_t best_n = 0;
  for (const auto& s : sizes)
    if (++count[s] > best_n) {
      best_n = count[s];
      best = s;
    }
  return best;
}

struct SkipProblem {
  fs::path file;
  std::string reason;
};

// Returns the colour (or grey) size the frames must have.
std::pair<int, int> SkipCheckImages(const SourceSpec& spec, std::vector<SkipProblem>* problems) {
  std::vector<std::pair<int, int>> image_size(spec.frames.size(), {0, 0}), sizes;
  std::vector<fs::path> image_file(spec.frames.size());
  for (size_t i = 0; i < spec.frames.size(); ++i) {
    for (const fs::path* p : {&spec.frames[i].color, &spec.frames[i].gray}) {
      std::error_code ec;
      if (p->empty() || !(*problems)[i].reason.empty()) continue;
      if (!fs::is_regular_file(*p, ec)) {
        (*problems)[i] = {*p, p->string() + ": file does not exist"};
        continue;
      }
      auto info = io::InspectImageFile(*p);
      if (!info.ok()) {
        (*problems)[i] = {*p, info.status().message()};
      } else if (info->width > 0) {
        image_size[i] = {info->width, info->height};
        image_file[i] = *p;
        sizes.push_back(image_size[i]);
      }
    }
  }
  const std::pair<int, int> want =
      spec.camera.width > 0 ? std::pair<int, int>{spec.camera.width, spec.camera.height} : SkipCommonSize(sizes);
  for (size_t i = 0; i < spec.frames.size(); ++i)
    if ((*problems)[i].reason.empty() && image_size[i].first > 0 && image_size[i] != want)
      (*problems)[i] = {
          image_file[i],
          SizeMismatch(image_file[i], image_size[i].first, image_size[i].second, want.first, want.second).message()};
  return want;
}

void SkipCheckDepth(const SourceSpec& spec, std::pair<int, int> image_size, std::vector<SkipProblem>* problems) {
  if (!spec.has_depth) return;
  std::vector<std::optional<io::ImageFileInfo>> info(spec.frames.size());
  std::vector<std::pair<int, int>> sizes;
  for (size_t i = 0; i < spec.frames.size(); ++i) {
    const fs::path& p = spec.frames[i].depth;
    std::error_code ec;
    if (p.empty() || !(*problems)[i].reason.empty()) continue;
    if (!fs::is_regular_file(p, ec)) {
      (*problems)[i] = {p, p.string() + ": file does not exist"};
      continue;
    }
    auto header = io::InspectImageFile(p);
    if (!header.ok()) {
      (*problems)[i] = {p, header.status().message()};
      continue;
    }
    info[i] = *header;
    if (header->format == "png") sizes.push_back({header->width, header->height});
  }
  const std::pair<int, int> want = spec.depth_registered && image_size.first > 0 ? image_size : SkipCommonSize(sizes);
  for (size_t i = 0; i < spec.frames.size(); ++i) {
    if (!info[i]) continue;
    if (Status st = io::CheckDepthFormat(spec.frames[i].depth, *info[i], want.first, want.second); !st.ok())
      (*problems)[i] = {spec.frames[i].depth, st.message()};
  }
}

// Leaves out the frames whose files fail (one warning each, naming the file), recording them.
void SkipBadFrames(SourceSpec* spec) {
  std::vector<SkipProblem> problems(spec->frames.size());
  const std::pair<int, int> image_size = SkipCheckImages(*spec, &problems);
  SkipCheckDepth(*spec, image_size, &problems);
  const bool per_frame_gt = spec->frame_gt.size() == spec->frames.size();
  std::vector<FrameRecord> kept;
  std::vector<std::optional<Rigid3d>> kept_gt;
  for (size_t i = 0; i < spec->frames.size(); ++i) {
    if (problems[i].reason.empty()) {
      kept.push_back(spec->frames[i]);
      if (per_frame_gt) kept_gt.push_back(spec->frame_gt[i]);
      continue;
    }
    spec->skipped.push_back({i, spec->frames[i].name, problems[i].file, problems[i].reason});
    const std::string message =
        "skipping frame " + std::to_string(i) + " ('" + spec->frames[i].name + "'): " + problems[i].reason;
    SEMSLAM_LOG_WARN("{}", message);
    spec->Add(Severity::kWarning, "frame_skipped", message);
  }
  if (kept.empty() && !spec->frames.empty())
    spec->Add(Severity::kError, "no_frames",
              spec->root.string() + ": every frame was skipped as bad (the first: " + problems[0].reason + ")");
  spec->frames = std::move(kept);
  if (per_frame_gt) spec->frame_gt = std::move(kept_gt);
}

// 2. Listed files that do not exist; returns per frame whether one of its files is missing.
std::vector<bool> CheckMissingFiles(SourceSpec* spec) {
  std::vector<fs::path> missing;
  std::vector<bool> frame_missing(spec->frames.size(), false);
  for (size_t i = 0; i < spec->frames.size(); ++i) {
    for (const fs::path* p : {&spec->frames[i].color, &spec->frames[i].gray, &spec->frames[i].depth}) {
      std::error_code ec;
      if (!p->empty() && !fs::is_regular_file(*p, ec)) {
        missing.push_back(*p);
        frame_missing[i] = true;
      }
    }
  }
  if (!missing.empty())
    spec->Add(Severity::kError, "missing_file",
             std::to_string(missing.size()) + " listed file(s) missing: " + JoinPaths(missing, 3));

  return frame_missing;
}

// 3. Stamp units / rate plausibility.
void CheckFrameRate(SourceSpec* spec) {
  std::vector<int64_t> stamps;
  for (const auto& f : spec->frames) stamps.push_back(f.t_ns);
  const double dt = MedianIntervalSeconds(stamps);
  if (dt > 0 && dt < 1e-5) {
    spec->Add(Severity::kError, "stamp_units",
             spec->root.string() + ": median frame interval is " + std::to_string(dt * 1e9) +
                 " ns; stamps written in seconds were probably read as nanoseconds");
  } else if (dt > 1e5) {
    spec->Add(Severity::kError, "stamp_units",
             spec->root.string() + ": median frame interval is " + std::to_string(dt) +
                 " s; stamps written in nanoseconds were probably read as seconds");
  }
}

// 4a. Resolution from the first readable frame (fills the camera size when the reader left it 0).
void CheckResolution(SourceSpec* spec, const std::vector<bool>& frame_missing) {
  auto first_ok = std::find(frame_missing.begin(), frame_missing.end(), false);
  if (first_ok != frame_missing.end()) {
    const FrameRecord& r = spec->frames[first_ok - frame_missing.begin()];
    int w = 0, h = 0;
    if (!r.color.empty()) {
      auto c = io::ReadColorImage(r.color);
      if (c.ok()) {
        w = c->width();
        h = c->height();
      } else {
        spec->Add(Severity::kError, "unreadable_file", c.status().message());
      }
    } else if (!r.gray.empty()) {
      auto g = io::ReadGrayImage(r.gray);
      if (g.ok()) {
        w = g->width();
        h = g->height();
      } else {
        spec->Add(Severity::kError, "unreadable_file", g.status().message());
      }
    }
    if (w > 0) {
      if (spec->camera.width == 0) {
        spec->camera.width = w;
        spec->camera.height = h;
      } else if (spec->camera.width != w || spec->camera.height != h) {
        spec->Add(Severity::kError, "resolution_mismatch",
                 (r.color.empty() ? r.gray : r.color).string() + ": image is " + std::to_string(w) + "x" +
                     std::to_string(h) + " but the calibration says " + std::to_string(spec->camera.width) + "x" +
                     std::to_string(spec->camera.height));
      }
    }
  }
  if (!spec->frames.empty()) {
    if (Status s = spec->camera.Check(); !s.ok() && spec->camera.width > 0)
      spec->Add(Severity::kError, "camera_invalid", spec->root.string() + ": camera " + s.message());
  }
}

// 4b. The size every depth image must have: the camera's when depth is registered to colour,
// else the size that the headers of the first, middle and last depth images agree on (the first
// one's when they all differ).
void SetDepthSize(SourceSpec* spec, const std::vector<bool>& frame_missing) {
  if (!spec->has_depth) return;
  if (spec->depth_registered) {
    spec->depth_width = spec->camera.width;
    spec->depth_height = spec->camera.height;
    return;
  }
  std::vector<size_t> with_depth;
  for (size_t i = 0; i < spec->frames.size(); ++i)
    if (!frame_missing[i] && !spec->frames[i].depth.empty()) with_depth.push_back(i);
  if (with_depth.empty()) return;
  std::vector<std::pair<int, int>> sizes;
  for (size_t k : {size_t{0}, with_depth.size() / 2, with_depth.size() - 1}) {
    auto info = io::InspectImageFile(spec->frames[with_depth[k]].depth);
    if (info.ok() && info->format == "png") sizes.push_back({info->width, info->height});
  }
  if (sizes.empty()) return;
  std::pair<int, int> pick = sizes.front();
  for (const auto& c : sizes)
    if (std::count(sizes.begin(), sizes.end(), c) >= 2) pick = c;
  spec->depth_width = pick.first;
  spec->depth_height = pick.second;
}

// The largest plausible median depth (m) of a dataset stored at `units_per_metre`: 20 m (indoor
// RGB-D sensors), or half the range the 16-bit PNG holds when the dataset chose a coarser scale
// for longer ranges (semslam's terrain synth: 200/m, 327 m; 1000/m: 32.8 m). The scale is the
// dataset's own declaration, so outdoor data stored at an outdoor scale passes.
double PlausibleMedianDepthMax(double units_per_metre) {
  if (!(units_per_metre > 0)) return 20.0;
  return std::max(20.0, 0.5 * 65535.0 / units_per_metre);
}

// 4c. Sample decode of the middle frame whose files exist: depth type, size and scale
// plausibility, and that frame's colour.
void CheckSampledDepth(SourceSpec* spec, const std::vector<bool>& frame_missing) {
  if (!spec->has_depth) return;
  // Sampled depth frame: the middle frame whose files exist.
  size_t mid = spec->frames.size() / 2;
  for (size_t k = 0; k < spec->frames.size(); ++k) {
    const size_t i = (mid + k) % spec->frames.size();
    if (!frame_missing[i] && !spec->frames[i].depth.empty()) {
      mid = i;
      break;
    }
  }
  if (mid < spec->frames.size() && !frame_missing[mid] && !spec->frames[mid].depth.empty()) {
    const fs::path& p = spec->frames[mid].depth;
    auto d = ReadFrameDepth(p, *spec);
    if (!d.ok()) {
      spec->Add(Severity::kError, FrameFileProblemCode(d.status()), d.status().message());
    } else {
      const DepthStats st = ComputeDepthStats(*d);
      if (st.valid == 0) {
        spec->Add(Severity::kWarning, "depth_empty", p.string() + ": sampled depth frame has no valid pixel");
      } else if (const double max_m = PlausibleMedianDepthMax(spec->depth_units_per_metre);
                 !IsPfmDepthFile(p) && (st.median_m < 0.1 || st.median_m > max_m)) {
        char buf[640];
        std::snprintf(buf, sizeof(buf),
                      "%s: median depth %.3f m at %g units per metre is implausible (expected 0.1-%.4g m: up to "
                      "20 m, or half of the %.4g m the 16-bit depth can hold at this scale); the depth scale is "
                      "probably wrong (raw median %.0f: 1000/m would give %.3f m, 5000/m %.3f m)",
                      p.string().c_str(), st.median_m, spec->depth_units_per_metre, max_m,
                      65535.0 / spec->depth_units_per_metre, st.median_m * spec->depth_units_per_metre,
                      st.median_m * spec->depth_units_per_metre / 1000.0,
                      st.median_m * spec->depth_units_per_metre / 5000.0);
        spec->Add(Severity::kWarning, "depth_scale_implausible", buf);
      }
    }
    // Also make sure the colour of that frame decodes.
    const fs::path& c = spec->frames[mid].color;
    if (!c.empty()) {
      auto ci = io::ReadColorImage(c);
      if (!ci.ok()) spec->Add(Severity::kError, "unreadable_file", ci.status().message());
    }
  }
}

// 5. Per-frame ground truth (the reader's own, else associated by stamp) and its coverage.
std::vector<std::optional<Rigid3d>> FrameGroundTruth(SourceSpec* spec, const OpenOptions& options) {
  std::vector<std::optional<Rigid3d>> frame_gt(spec->frames.size());
  if (!spec->frame_gt.empty()) {
    frame_gt = spec->frame_gt;
  } else if (spec->gt) {
    for (size_t i = 0; i < spec->frames.size(); ++i) frame_gt[i] = GtAt(*spec->gt, spec->frames[i].t_ns, options);
  }
  size_t covered = 0;
  size_t first_uncovered = spec->frames.size();
  for (size_t i = 0; i < frame_gt.size(); ++i) {
    if (frame_gt[i]) {
      ++covered;
    } else if (first_uncovered == spec->frames.size()) {
      first_uncovered = i;
    }
  }
  if (!spec->frames.empty()) {
    if (!spec->gt && spec->frame_gt.empty()) {
      spec->Add(Severity::kInfo, "no_ground_truth", spec->root.string() + ": the dataset has no ground truth");
    } else if (covered < spec->frames.size()) {
      char buf[512];
      std::snprintf(buf, sizeof(buf),
                    "ground truth covers %.1f%% of the frames (%zu of %zu); first frame without GT: '%s' at t=%s s",
                    100.0 * covered / spec->frames.size(), covered, spec->frames.size(),
                    spec->frames[first_uncovered].name.c_str(),
                    FormatNsAsSeconds(spec->frames[first_uncovered].t_ns, 6).c_str());
      spec->Add(Severity::kWarning, covered == 0 ? "gt_no_overlap" : "gt_partial_coverage", buf);
    }
  }

  return frame_gt;
}

// 7. IMU sorted; per-frame ranges imu_begin (frames + 1 entries); overlap with the frames.
std::vector<size_t> ImuRanges(SourceSpec* spec) {
  std::stable_sort(spec->imu.begin(), spec->imu.end(),
                   [](const ImuSample& a, const ImuSample& b) { return a.t_ns < b.t_ns; });
  std::vector<size_t> imu_begin(spec->frames.size() + 1, 0);
  if (!spec->imu.empty()) {
    // imu_begin[i] = first sample with t > t_{i-1}; imu_begin[0] = 0 (frame 0 gets every sample
    // up to and including its stamp).
    for (size_t i = 1; i <= spec->frames.size(); ++i) {
      const int64_t t_prev = spec->frames[i - 1].t_ns;
      imu_begin[i] = std::upper_bound(spec->imu.begin(), spec->imu.end(), t_prev,
                                      [](int64_t t, const ImuSample& s) { return t < s.t_ns; }) -
                     spec->imu.begin();
    }
    if (!spec->frames.empty()) {
      const int64_t f0 = spec->frames.front().t_ns, f1 = spec->frames.back().t_ns;
      const int64_t i0 = spec->imu.front().t_ns, i1 = spec->imu.back().t_ns;
      if (i1 < f0 || i0 > f1) {
        std::string hint;
        const double ratio = std::abs(static_cast<double>(i0)) / std::max(1.0, std::abs(static_cast<double>(f0)));
        if (ratio > 1e8 || ratio < 1e-8) hint = " (the IMU and frame stamps differ by ~1e9: a seconds/ns mix-up)";
        spec->Add(Severity::kWarning, "imu_no_overlap",
                 "IMU samples (" + FormatNsAsSeconds(i0, 6) + ".." + FormatNsAsSeconds(i1, 6) +
                     " s) do not overlap the frames (" + FormatNsAsSeconds(f0, 6) + ".." + FormatNsAsSeconds(f1, 6) +
                     " s)" + hint);
      } else if (i0 > f0 || i1 < f1) {
        spec->Add(Severity::kWarning, "imu_partial_coverage",
                 "IMU samples (" + FormatNsAsSeconds(i0, 6) + ".." + FormatNsAsSeconds(i1, 6) +
                     " s) cover only part of the frames (" + FormatNsAsSeconds(f0, 6) + ".." +
                     FormatNsAsSeconds(f1, 6) + " s)");
      }
    }
  }

  return imu_begin;
}

// The first error diagnostics as one message, or Ok when there are none.
Status ErrorDiagnostics(const SourceSpec& spec) {
  std::string errors;
  size_t n = 0;
  for (const auto& d : spec.diagnostics) {
    if (d.severity != Severity::kError) continue;
    if (n++ < 3) errors += (errors.empty() ? "" : "; ") + d.message + " [" + d.code + "]";
  }
  if (n > 0) {
    if (n > 3) errors += "; and " + std::to_string(n - 3) + " more";
    return FailedPrecondition(spec.root.string() + " (layout " + spec.layout + "): " + errors);
  }
  return Status::Ok();
}

}  // namespace

Expected<std::unique_ptr<FrameSource>> Finalize(SourceSpec spec, const OpenOptions& options) {
  SortFrames(&spec);
  if (options.skip_bad_frames) SkipBadFrames(&spec);
  const std::vector<bool> frame_missing = CheckMissingFiles(&spec);
  CheckFrameRate(&spec);
  CheckResolution(&spec, frame_missing);
  SetDepthSize(&spec, frame_missing);
  CheckSampledDepth(&spec, frame_missing);
  std::vector<std::optional<Rigid3d>> frame_gt = FrameGroundTruth(&spec, options);
  // 6. Gravity: the reader's, else a gravity-direction.txt beside the data.
  if (!spec.gravity_world) ReadGravityDirectionFile(&spec);
  std::vector<size_t> imu_begin = ImuRanges(&spec);
  if (options.fail_on_error_diagnostics) SEMSLAM_RETURN_IF_ERROR(ErrorDiagnostics(spec));
  return std::unique_ptr<FrameSource>(new SpecSource(std::move(spec), std::move(frame_gt), std::move(imu_begin)));
}

}  // namespace internal
}  // namespace semslam::datasets
