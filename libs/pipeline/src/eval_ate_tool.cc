#include "semslam/pipeline/eval_ate_tool.h"

#include <iostream>

#include "options_json.h"
#include "run_record.h"
#include "staging.h"
#include "semslam/core/timer.h"
#include "semslam/datasets/frame_source.h"

namespace semslam::pipeline {
namespace {

namespace fs = std::filesystem;

// A dataset folder as --gt: its ground truth, read without decoding a frame (no image codecs).
Expected<Trajectory> LoadDatasetGroundTruth(const fs::path& dir) { return datasets::ReadGroundTruth(dir); }

nlohmann::json PathStrings(const std::vector<fs::path>& paths) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& p : paths) j.push_back(p.string());
  return j;
}

// Merges into `dir` (the staging folder) and writes run.json there.
Expected<eval::CompareSummary> CompareAndRecord(const eval::CompareOptions& options, const fs::path& dir,
                                                const ToolContext& context, const Stopwatch& watch) {
  eval::CompareOptions staged = options;
  staged.out_dir = dir;
  SEMSLAM_ASSIGN_OR_RETURN(eval::CompareSummary summary, eval::RunCompare(staged));
  for (auto& p : summary.written) p = Unstaged(p, dir, options.out_dir);
  RunRecord record;
  record.options = options;
  record.inputs["compare"] = PathStrings(options.result_paths);
  record.results["rows"] = summary.rows;
  record.timings["total_s"] = watch.ElapsedSeconds();
  SEMSLAM_RETURN_IF_ERROR(WriteRunJson(dir, context, record));
  return summary;
}

// Evaluates into `dir` (the staging folder) and writes run.json there.
Expected<eval::EvalAteSummary> EvaluateAndRecord(const eval::EvalAteOptions& options, const fs::path& dir,
                                                 const ToolContext& context, const Stopwatch& watch) {
  eval::EvalAteOptions staged = options;
  staged.out_dir = dir;
  SEMSLAM_ASSIGN_OR_RETURN(eval::EvalAteSummary summary, eval::RunEvalAte(staged));
  for (auto& p : summary.written) p = Unstaged(p, dir, options.out_dir);
  RunRecord record;
  record.options = options;
  record.inputs = {{"gt", options.gt_path.string()},
                   {"est", PathStrings(options.est_paths)},
                   {"runs", PathStrings(options.run_paths)}};
  record.results = summary;
  record.timings["total_s"] = watch.ElapsedSeconds();
  SEMSLAM_RETURN_IF_ERROR(WriteRunJson(dir, context, record));
  return summary;
}

}  // namespace

Expected<eval::CompareSummary> RunCompareTool(const eval::CompareOptions& options, const ToolContext& context) {
  Stopwatch watch;
  SEMSLAM_ASSIGN_OR_RETURN(eval::CompareSummary summary, RunStaged(options.out_dir, context, [&](const fs::path& dir) {
                             return CompareAndRecord(options, dir, context, watch);
                           }));
  std::cout << "compared " << summary.rows << " rows into " << options.out_dir.string() << "\n";
  return summary;
}

Expected<eval::EvalAteSummary> RunEvalAteTool(eval::EvalAteOptions options, const ToolContext& context) {
  Stopwatch watch;
  std::error_code ec;
  if (!options.gt_path.empty() && fs::is_directory(options.gt_path, ec)) options.gt_loader = LoadDatasetGroundTruth;
  SEMSLAM_ASSIGN_OR_RETURN(eval::EvalAteSummary summary, RunStaged(options.out_dir, context, [&](const fs::path& dir) {
                             return EvaluateAndRecord(options, dir, context, watch);
                           }));

  for (const auto& e : summary.estimates) {
    std::cout << e.name << ": ate.rmse " << e.ate.translation_m.rmse << " m, pairs " << e.matches.size()
              << ", scale " << e.alignment.scale() << ", rotation rmse " << e.ate.rotation_deg.rmse << " deg\n";
  }
  if (summary.runs) {
    std::cout << "runs: " << summary.runs->successes << "/" << summary.runs->runs.size()
              << " successful, median ATE " << summary.runs->ate_rmse_m.median << " m\n";
  }
  return summary;
}

}  // namespace semslam::pipeline
