// eval_objects' evaluation (docs/tools/eval_objects.md): reads an object map and its ground truth
// (objects.json, io/object_map_io.h), optionally tracks and GT tracks (tracks.txt), computes the
// metrics of object_metrics.h and writes the result tables. The I/O edge of those pure metrics.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "semslam/core/status.h"
#include "semslam/eval/object_metrics.h"

namespace semslam::eval {

struct EvalObjectsOptions {
  std::filesystem::path est_path;        // objects.json of the map (required)
  std::filesystem::path gt_path;         // GT objects.json (default with dataset: DATASET/gt_objects.json)
  std::filesystem::path tracks_path;     // tracks.txt (optional: the MOT metrics)
  std::filesystem::path gt_tracks_path;  // GT tracks.txt (default with dataset: DATASET/gt_tracks.txt)
  std::filesystem::path dataset;         // a `dataset synth` folder supplying the GT files
  std::filesystem::path out_dir;
  ObjectDetectionOptions detection;
  TrackingOptions tracking;
  std::vector<std::string> table_formats = {"md", "csv", "json"};  // of md, csv, json, tex

  Status Check() const;  // errors name the option
};

struct EvalObjectsSummary {
  std::filesystem::path gt_path, gt_tracks_path;  // as resolved
  ObjectDetectionResult detection;
  std::optional<TrackingResult> tracking;
  std::vector<std::filesystem::path> written;
  std::vector<std::string> warnings;
};

// The GT paths as resolved from --dataset (unchanged when given).
EvalObjectsOptions ResolveEvalObjectsInputs(const EvalObjectsOptions& options);

// Reads (errors name the file), evaluates, writes OUT/objects_metrics.<fmt> (metric, value) and
// OUT/objects_classes.<fmt> (per class) for each table format.
Expected<EvalObjectsSummary> RunEvalObjects(const EvalObjectsOptions& options);

}  // namespace semslam::eval
