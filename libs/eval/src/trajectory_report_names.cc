// eval_ate's default table labels: method names from the run that wrote an estimate (its
// run.json), sequence names from the GT's dataset.
#include <array>
#include <optional>

#include <nlohmann/json.hpp>

#include "semslam/core/file_util.h"
#include "semslam/eval/trajectory_report.h"

namespace semslam::eval {
namespace fs = std::filesystem;

namespace {

// File stems that name a role, not a sequence or a method.
bool IsGenericStem(const std::string& stem) {
  static const std::array<const char*, 11> kGeneric = {"groundtruth", "ground_truth", "gt",         "data",
                                                       "poses",       "pose",         "trajectory", "traj",
                                                       "estimate",    "groundtruth_ecef", "stamped_groundtruth"};
  for (const char* g : kGeneric)
    if (stem == g) return true;
  return false;
}

// Folders inside a dataset that hold its GT file (EuRoC: mav0/state_groundtruth_estimate0/data.csv).
bool IsDatasetSubfolder(const std::string& name) {
  return name == "mav0" || name == "state_groundtruth_estimate0" || name == "vicon0" || name == "leica0" ||
         name == "groundtruth" || name == "gt";
}

// The last non-empty component of a folder path ("a/b/" -> "b", "." -> the current folder's name).
std::string FolderName(const fs::path& dir) {
  std::error_code ec;
  fs::path p = fs::absolute(dir, ec).lexically_normal();
  if (ec) p = dir.lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  return p.filename().string();
}

}  // namespace

// eval_ate's own outputs (aligned.txt) and a dataset's files (dataset synth/convert) come from no
// method.
static bool IsMethodRun(const std::optional<RunInfo>& info) {
  return info && !info->tool.empty() && info->tool != "eval_ate" && info->tool.rfind("dataset", 0) != 0;
}

std::optional<RunInfo> ReadRunInfo(const fs::path& file) {
  const fs::path run = file.parent_path() / "run.json";
  std::error_code ec;
  if (!fs::is_regular_file(run, ec)) return std::nullopt;
  auto text = ReadFileToString(run);
  if (!text.ok()) return std::nullopt;
  const nlohmann::json j = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || !j.contains("tool") || !j["tool"].is_string()) return std::nullopt;
  RunInfo info;
  info.tool = j["tool"].get<std::string>();
  if (j.contains("config") && j["config"].is_string()) info.config = j["config"].get<std::string>();
  if (j.contains("inputs") && j["inputs"].is_object()) {
    const auto& in = j["inputs"];
    if (in.contains("dataset") && in["dataset"].is_string()) info.dataset = in["dataset"].get<std::string>();
  }
  return info;
}

std::string DefaultMethodName(const fs::path& est_path) {
  const auto info = ReadRunInfo(est_path);
  if (IsMethodRun(info)) {
    std::string name = info->tool;
    if (!info->config.empty()) name += ":" + fs::path(info->config).stem().string();
    return name;
  }
  return est_path.stem().string();
}

std::string DefaultSequenceName(const EvalAteOptions& options) {
  if (!options.sequence.empty()) return options.sequence;
  std::error_code ec;
  if (fs::is_directory(options.gt_path, ec)) return FolderName(options.gt_path);
  std::vector<fs::path> est = options.est_paths;
  est.insert(est.end(), options.run_paths.begin(), options.run_paths.end());
  for (const auto& p : est) {
    const auto info = ReadRunInfo(p);
    if (IsMethodRun(info) && !info->dataset.empty()) return FolderName(info->dataset);
  }
  const std::string stem = options.gt_path.stem().string();
  if (!IsGenericStem(stem)) return stem;
  // A dataset's GT file: the dataset folder's name.
  fs::path dir = fs::absolute(options.gt_path, ec).lexically_normal().parent_path();
  if (ec) return stem;
  while (IsDatasetSubfolder(dir.filename().string()) && dir.parent_path() != dir) dir = dir.parent_path();
  const std::string name = dir.filename().string();
  return name.empty() ? stem : name;
}

}  // namespace semslam::eval
