// vio_run: RGB-D odometry over a dataset folder.
//   vio_run --dataset PATH --out DIR [--config FILE] [--seed S]
// Writes DIR/trajectory.txt (TUM, one pose per input frame, world_from_cam), keyframes.txt,
// timings.csv, features.csv, tracking.txt and run.json.
#include <nlohmann/json.hpp>

#include "semslam/core/logging.h"
#include "semslam/core/memory.h"
#include "semslam/core/timer.h"
#include "semslam/tools/tool_common.h"
#include "semslam/vio/vio_run.h"

int main(int argc, char** argv) {
  semslam::RetainFreedHeapMemory();
  using namespace semslam;
  vio::VioRunOptions options;
  tools::CommonFlags common;
  std::string dataset, out, config, labels, detector = vio::DetectorTypeName(options.odometry.tracker.detector);
  uint64_t seed = options.seed;
  size_t max_frames = 0;
  int max_features = options.odometry.tracker.max_features;
  std::vector<int> dynamic_classes;
  std::string unregistered_depth = options.unregistered_depth, layout = options.layout;

  CLI::App app{"RGB-D odometry (FAST + KLT front-end, Ceres sliding window) over a dataset folder"};
  app.add_option("--dataset", dataset, "dataset folder (any layout the datasets library reads)")->required();
  app.add_option("--out", out, "output folder")->required();
  app.add_option("--config", config, "YAML/JSON options file (see configs/vio/default.yaml); CLI flags override it");
  app.add_option("--seed", seed, "RANSAC seed")->capture_default_str();
  app.add_option("--max_frames", max_frames, "process at most this many frames (0 = all)")->capture_default_str();
  app.add_option("--layout", layout, "dataset layout or auto")->capture_default_str();
  app.add_option("--detector", detector, "fast, shi_tomasi or orb")->capture_default_str();
  app.add_option("--max_features", max_features, "target number of tracked features")->capture_default_str();
  app.add_option("--labels", labels, "segment output folder: pixels of --dynamic_classes are ignored");
  app.add_option("--dynamic_classes", dynamic_classes, "class ids to ignore (default with --labels: person)");
  app.add_option("--unregistered_depth", unregistered_depth,
                 "depth not registered to colour: register (reproject with the depth camera) or as_is")
      ->capture_default_str();
  tools::AddCommonFlags(app, &common);
  if (const int code = tools::ParseOrExit(app, argc, argv); code >= 0) return code;
  if (auto s = tools::ApplyCommonFlags(common); !s.ok()) return tools::ReportStatus("vio_run", s);

  if (!config.empty()) {
    if (auto s = vio::LoadVioConfig(config, &options); !s.ok()) return tools::ReportStatus("vio_run", s);
  }
  options.dataset = dataset;
  options.out_dir = out;
  options.labels_dir = labels;
  if (app.count("--seed") || config.empty()) options.seed = seed;
  if (app.count("--max_frames")) options.max_frames = max_frames;
  if (app.count("--layout")) options.layout = layout;
  if (app.count("--unregistered_depth")) options.unregistered_depth = unregistered_depth;
  if (app.count("--max_features")) options.odometry.tracker.max_features = max_features;
  if (app.count("--dynamic_classes")) options.dynamic_classes = dynamic_classes;
  if (app.count("--detector")) {
    auto d = vio::ParseDetectorType(detector);
    if (!d.ok()) return tools::ReportStatus("vio_run", d.status());
    options.odometry.tracker.detector = *d;
  }
  options.odometry.seed = options.seed;
  if (!common.quiet) options.progress = LogProgress(2.0);

  Stopwatch watch;
  auto summary = vio::RunVio(options);
  if (!summary.ok()) return tools::ReportStatus("vio_run", summary.status());

  tools::RunInfo info;
  info.tool = "vio_run";
  info.command_line = tools::CommandLine(argc, argv);
  info.options = nlohmann::json::parse(vio::VioOptionsToJson(options));
  info.inputs = {{"dataset", dataset}, {"config", config}, {"labels", labels}};
  info.results = nlohmann::json::parse(summary->ToJson());
  info.timings = {{"wall_s", watch.ElapsedSeconds()},
                  {"frontend_median_ms", summary->frontend.median_ms},
                  {"tracking_median_ms", summary->tracking.median_ms},
                  {"backend_median_ms", summary->backend.median_ms},
                  {"total_median_ms", summary->total.median_ms}};
  if (auto s = tools::WriteRunJson(out, info); !s.ok()) return tools::ReportStatus("vio_run", s);
  SEMSLAM_LOG_INFO(
      "vio_run: {} frames, {} keyframes, {} tracked, {} lost, {} re-initializations; "
      "median ms/frame front-end {:.2f} tracking {:.2f} back-end(kf) {:.2f}",
      summary->frames, summary->keyframes, summary->tracked_frames, summary->lost_frames, summary->reinitializations,
      summary->frontend.median_ms, summary->tracking.median_ms, summary->backend.median_ms);
  return 0;
}
