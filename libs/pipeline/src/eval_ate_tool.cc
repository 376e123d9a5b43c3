#include "semslam/pipeline/eval_ate_tool.h"

#include <iostream>

#include "compare_record.h"
#include "options_json.h"
#include "run_record.h"
#include "staging.h"
#include "semslam/core/logging.h"
#include "semslam/core/timer.h"
#include "semslam/datasets/frame_source.h"
#include "semslam/io/calibration_io.h"

namespace semslam::pipeline {
namespace {

namespace fs = std::filesystem;

// A dataset folder as --gt: its ground truth (world_from_cam of the colour camera), read without
// decoding a frame (no image codecs).
Expected<Trajectory> LoadDatasetGroundTruth(const fs::path& dir) { return datasets::ReadGroundTruth(dir); }

// A dataset folder's camera-IMU extrinsic, read from its calibration files through the io codecs
// (no frame is opened, so eval_ate links no image codecs): EuRoC's cam0/imu0 sensor.yaml
// (imu_from_cam = body_from_imu^-1 * body_from_cam, as the EuRoC reader composes it), or a
// calibration.yaml's imu_from_cam (synthetic and converted datasets).
Expected<Rigid3d> ImuFromCam(const fs::path& dir) {
  std::error_code ec;
  const fs::path mav = fs::is_directory(dir / "mav0", ec) ? dir / "mav0" : dir;
  if (fs::exists(mav / "cam0" / "sensor.yaml", ec)) {
    SEMSLAM_ASSIGN_OR_RETURN(const io::EurocCameraCalibration cam, io::ReadEurocCameraYaml(mav / "cam0" / "sensor.yaml"));
    Rigid3d body_from_imu;
    if (fs::exists(mav / "imu0" / "sensor.yaml", ec)) {
      SEMSLAM_ASSIGN_OR_RETURN(const io::EurocImuCalibration imu, io::ReadEurocImuYaml(mav / "imu0" / "sensor.yaml"));
      body_from_imu = imu.body_from_imu;
    }
    return body_from_imu.Inverse() * cam.body_from_cam;
  }
  if (fs::exists(dir / "calibration.yaml", ec)) {
    SEMSLAM_ASSIGN_OR_RETURN(const io::Calibration c, io::ReadCalibrationYaml(dir / "calibration.yaml"));
    if (c.imu_from_cam) return *c.imu_from_cam;
  }
  return FailedPrecondition(dir.string() +
                            ": --gt_frame body: no camera-IMU extrinsic found (EuRoC mav0/cam0/sensor.yaml or a "
                            "calibration.yaml with imu_from_cam), so its ground truth is only available in the colour "
                            "camera's frame (--gt_frame camera)");
}

// --gt_frame body: world_from_imu = world_from_cam * cam_from_imu.
Expected<Trajectory> LoadDatasetBodyGroundTruth(const fs::path& dir) {
  SEMSLAM_ASSIGN_OR_RETURN(const Trajectory gt, datasets::ReadGroundTruth(dir));
  SEMSLAM_ASSIGN_OR_RETURN(const Rigid3d imu_from_cam, ImuFromCam(dir));
  return gt.RightMultiplied(imu_from_cam.Inverse());
}

// Which frame a dataset folder's GT is in, as one info line (and results.json gt.frame).
void LogGroundTruthFrame(const eval::EvalAteOptions& o) {
  const auto layout = datasets::DetectLayout(o.gt_path);
  const std::string what = layout.ok() ? "a " + *layout + " dataset" : std::string("a dataset folder");
  if (o.gt_frame == "body") {
    SEMSLAM_LOG_INFO("--gt {} is {}: ground truth in the IMU/body frame (world_from_imu, --gt_frame body)",
                     o.gt_path.string(), what);
  } else {
    SEMSLAM_LOG_INFO(
        "--gt {} is {}: ground truth in the colour camera's frame (world_from_cam{}); for estimates of the IMU/body "
        "frame use --gt_frame body",
        o.gt_path.string(), what, layout.ok() && *layout == "euroc" ? ", from the body GT and cam0's T_BS" : "");
  }
}

nlohmann::json PathStrings(const std::vector<fs::path>& paths) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& p : paths) j.push_back(p.string());
  return j;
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
  record.warnings = summary.warnings;
  record.timings["total_s"] = watch.ElapsedSeconds();
  SEMSLAM_RETURN_IF_ERROR(WriteRunJson(dir, context, record));
  return summary;
}

}  // namespace

Expected<eval::CompareSummary> RunCompareTool(const eval::CompareOptions& options, const ToolContext& context) {
  StagedComparison c;
  c.out_dir = options.out_dir;
  c.options = options;
  c.inputs = options.result_paths;
  c.baseline = options.baseline;
  c.max_regression_pct = options.max_regression_pct;
  c.compare = [&](const fs::path& dir) {
    eval::CompareOptions staged = options;
    staged.out_dir = dir;
    return eval::RunCompare(staged);
  };
  return RunStagedComparison(c, context);
}

Expected<eval::EvalAteSummary> RunEvalAteTool(eval::EvalAteOptions options, const ToolContext& context) {
  Stopwatch watch;
  std::error_code ec;
  if (!options.gt_path.empty() && fs::is_directory(options.gt_path, ec)) {
    options.gt_loader = options.gt_frame == "body" ? LoadDatasetBodyGroundTruth : LoadDatasetGroundTruth;
    if (!context.quiet) LogGroundTruthFrame(options);
  } else if (options.gt_frame == "body") {
    return InvalidArgument("--gt_frame body needs a dataset folder as --gt (" + options.gt_path.string() +
                           " is a file: its poses are whatever frame the file holds)");
  }
  SEMSLAM_ASSIGN_OR_RETURN(eval::EvalAteSummary summary, RunStaged(options.out_dir, context, [&](const fs::path& dir) {
                             return EvaluateAndRecord(options, dir, context, watch);
                           }));

  for (const auto& e : summary.estimates) {
    std::cout << e.name << ": ate.rmse " << e.ate.translation_m.rmse << " m, pairs " << e.matches.size()
              << ", scale " << e.alignment.scale() << ", rotation rmse " << e.ate.rotation_deg.rmse << " deg\n";
  }
  for (const auto& t : summary.trajectories) {
    std::cout << t.name << ": " << t.poses << " poses, duration " << t.duration_s << " s, path length "
              << t.path_length_m << " m, mean speed " << t.mean_speed_m_s << " m/s\n";
  }
  if (!summary.estimates.empty())
    std::cout << "alignment (gt_from_est, for --transform): " << (options.out_dir / "alignment.txt").string() << "\n";
  if (summary.runs) {
    std::cout << "runs: " << summary.runs->successes << "/" << summary.runs->runs.size()
              << " successful, median ATE " << summary.runs->ate_rmse_m.median << " m\n";
  }
  return summary;
}

}  // namespace semslam::pipeline
