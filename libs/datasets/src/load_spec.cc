// The layout detection and dispatch to the readers, apart from Finalize (spec_source.cc), so that
// reading a dataset's ground truth alone decodes no image and links no image codecs.
#include <system_error>
#include <vector>

#include "spec_source.h"

namespace semslam::datasets {
namespace fs = std::filesystem;

std::vector<std::string> SupportedLayouts() {
  return {"tum", "icl_nuim", "7scenes", "3dmatch", "replica", "redwood", "euroc", "eth3d", "synth", "posed_rgbd",
          "middlebury_mview", "strecha"};
}

namespace {

bool Exists(const fs::path& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}

bool HasGtFreiburg(const fs::path& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.size() > 12 && n.substr(n.size() - 12) == ".gt.freiburg") return true;
  }
  return false;
}

bool IsReplica(const fs::path& dir) {
  std::error_code ec;
  if (fs::is_directory(dir / "results", ec) &&
      (Exists(dir / "traj.txt") || Exists(dir / "cam_params.json") || Exists(dir.parent_path() / "cam_params.json")))
    return true;
  if (!Exists(dir / "cam_params.json")) return false;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (fs::is_directory(e.path() / "results", ec)) return true;
  return false;
}

bool IsRedwoodDir(const fs::path& d) {
  std::error_code ec;
  return (fs::is_directory(d / "color", ec) || fs::is_directory(d / "image", ec)) && fs::is_directory(d / "depth", ec);
}

// images/ (or color/) + depth/ + K.txt + poses.txt: the generic posed RGB-D folder.
bool IsPosedRgbdDir(const fs::path& d) {
  std::error_code ec;
  return (fs::is_directory(d / "images", ec) || fs::is_directory(d / "color", ec)) &&
         fs::is_directory(d / "depth", ec) && Exists(d / "K.txt") && Exists(d / "poses.txt");
}

bool HasSevenScenesSequences(const fs::path& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_directory() && internal::HasFrameFiles7Scenes(e.path())) return true;
  return false;
}

}  // namespace

Expected<std::string> DetectLayout(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return NotFound(path.string() + ": no such folder");
  if (!fs::is_directory(path, ec))
    return InvalidArgument(path.string() + ": is not a folder (expected a dataset folder)");
  if (Exists(path / "semslam_synth.json")) return std::string("synth");
  if (fs::is_directory(path / "mav0", ec) || (Exists(path / "cam0" / "data.csv"))) return std::string("euroc");
  if (Exists(path / "rgb.txt")) {
    if (Exists(path / "calibration.txt") && !Exists(path / "calibration.yaml")) return std::string("eth3d");
    if (HasGtFreiburg(path)) return std::string("icl_nuim");
    return std::string("tum");
  }
  if (Exists(path / "associations.txt") || HasGtFreiburg(path)) return std::string("icl_nuim");
  if (internal::HasFrameFiles7Scenes(path) || HasSevenScenesSequences(path)) {
    // Decided from the data by the reader ("7scenes" or "3dmatch").
    internal::SourceSpec probe;
    OpenOptions o;
    if (internal::LoadSevenScenes(path, o, "", &probe).ok()) return probe.layout;
    return std::string("3dmatch");
  }
  if (IsPosedRgbdDir(path)) return std::string("posed_rgbd");
  if (IsReplica(path)) return std::string("replica");
  if (IsRedwoodDir(path)) return std::string("redwood");
  if (!internal::FindMiddleburyParFile(path).empty()) return std::string("middlebury_mview");
  if (!internal::FindStrechaCameraDir(path).empty()) return std::string("strecha");
  for (const auto& e : fs::directory_iterator(path, ec))
    if (e.is_directory() && IsRedwoodDir(e.path())) return std::string("redwood");
  return NotFound(path.string() +
                  ": no known dataset layout (looked for semslam_synth.json; mav0/ (EuRoC); rgb.txt (TUM, ETH3D "
                  "with calibration.txt); associations.txt or *.gt.freiburg (ICL-NUIM); frame-XXXXXX.color.* "
                  "(7-Scenes/3DMatch, also in seq-XX/); images/ or color/ + depth/ + K.txt + poses.txt (posed RGB-D); "
                  "results/ + traj.txt or cam_params.json (Replica); color/ + depth/ (Redwood); one *_par.txt "
                  "(Middlebury multi-view); *.camera files, also in gt_dense_cameras/ (Strecha))");
}

namespace internal {

Expected<SourceSpec> LoadSpec(const fs::path& path_in, const OpenOptions& options) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  std::string layout = options.layout;
  fs::path path = path_in;
  if (layout == "auto") {
    auto detected = DetectLayout(path);
    if (!detected.ok()) {
      // An unpacked archive often wraps the sequence in one folder (TUM's .tgz): look inside.
      std::error_code ec;
      std::vector<fs::path> dirs;
      if (fs::is_directory(path, ec))
        for (const auto& e : fs::directory_iterator(path, ec))
          if (e.is_directory() && e.path().filename().string().rfind('.', 0) != 0) dirs.push_back(e.path());
      if (dirs.size() != 1) return detected.status();
      auto inner = DetectLayout(dirs.front());
      if (!inner.ok()) return detected.status();
      path = dirs.front();
      detected = inner;
    }
    layout = *detected;
  } else {
    std::error_code ec;
    if (!fs::is_directory(path, ec)) return NotFound(path.string() + ": no such folder");
  }
  internal::SourceSpec spec;
  Status s;
  if (layout == "tum" || layout == "eth3d" || layout == "synth") {
    s = internal::LoadTum(path, options, layout, &spec);
  } else if (layout == "icl_nuim") {
    s = internal::LoadIclNuim(path, options, &spec);
  } else if (layout == "7scenes" || layout == "3dmatch") {
    s = internal::LoadSevenScenes(path, options, layout, &spec);
  } else if (layout == "replica") {
    s = internal::LoadReplica(path, options, &spec);
  } else if (layout == "redwood") {
    s = internal::LoadRedwood(path, options, &spec);
  } else if (layout == "euroc") {
    s = internal::LoadEuroc(path, options, &spec);
  } else if (layout == "posed_rgbd") {
    s = internal::LoadPosedRgbd(path, options, &spec);
  } else if (layout == "middlebury_mview") {
    s = internal::LoadMiddleburyMview(path, options, &spec);
  } else if (layout == "strecha") {
    s = internal::LoadStrecha(path, options, &spec);
  } else {
    return InvalidArgument("unknown layout '" + layout + "'");
  }
  if (!s.ok()) return s.WithContext("reading " + path.string() + " as " + layout);
  return spec;
}

}  // namespace internal

Expected<Trajectory> ReadGroundTruth(const fs::path& path, const OpenOptions& options) {
  SEMSLAM_ASSIGN_OR_RETURN(const internal::SourceSpec spec, internal::LoadSpec(path, options));
  // Ground-truth errors (poses with NaN/inf, not rigid, unreadable) fail as OpenDataset fails.
  if (options.fail_on_error_diagnostics)
    for (const auto& d : spec.diagnostics)
      if (d.severity == Severity::kError && d.code.rfind("gt_", 0) == 0)
        return FailedPrecondition(path.string() + " (layout " + spec.layout + "): " + d.message + " [" + d.code + "]");
  if (!spec.gt || spec.gt->empty())
    return FailedPrecondition(path.string() + ": the dataset (layout " + spec.layout + ") has no ground-truth trajectory");
  return *spec.gt;
}

}  // namespace semslam::datasets
