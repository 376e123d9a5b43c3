// RunMapObjects: the map_objects pipeline as a library call (docs/tools/map_objects.md). Reads the
// dataset's frames with mapping::FeedFusionFrames (any layout, ground truth or --trajectory poses,
// fuse_tsdf's depth filter and frame selection), each frame's labels/, instances/ and optional
// confidence/ or detections.json scores from a segmentation folder (io::SegmentationFolderReader),
// builds the object map (object_map.h) and tracks the per-frame boxes (tracker.h). Writes into
// out_dir: objects.json and tracks.txt (io/object_map_io.h), objects.ply (the objects' points,
// coloured by object, with label and instance = object id) and boxes.ply (box edges as a line set).
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "semslam/core/progress.h"
#include "semslam/core/skipped_frame.h"
#include "semslam/core/status.h"
#include "semslam/core/timer.h"
#include "semslam/objects/cooccurrence_crf.h"
#include "semslam/objects/object_map.h"
#include "semslam/objects/observation.h"
#include "semslam/objects/support.h"
#include "semslam/objects/tracker.h"

namespace semslam::objects {

struct MapObjectsOptions {
  std::filesystem::path dataset;       // required
  std::string layout = "auto";
  std::filesystem::path trajectory;    // world_from_cam; empty = the dataset's ground truth
  std::filesystem::path transform;     // as fuse_tsdf --transform
  double max_pose_time_diff_s = 0.05;
  bool skip_unposed_frames = false;
  bool skip_bad_frames = false;            // as fuse_tsdf --skip_bad_frames
  std::filesystem::path segmentation_dir;  // required: labels/, instances/, labels.csv
  std::filesystem::path out_dir;           // required
  size_t first_frame = 0;
  size_t stride = 1;
  size_t max_frames = 0;
  double min_depth_m = 0.1;
  double max_depth_m = 5.0;
  double depth_units_per_metre = 0.0;
  // Object classes: names of the label set; empty = every class but excluded_classes.
  std::vector<std::string> classes;
  std::vector<std::string> excluded_classes = {"unknown", "floor", "wall", "ceiling"};
  ObservationOptions observation;
  ObjectMapOptions map;
  TrackerOptions tracker;
  // The co-occurrence CRF over the final map (cooccurrence_crf.h): a class-pair count table
  // (CSV; configs/objects/cooccurrence_synth.csv is learned from generated scenes); empty = off.
  std::filesystem::path cooccurrence;
  CooccurrenceCrfOptions crf;
  // An object is dynamic when a track that followed it had its filtered centre more than this
  // outside the object's (accumulated) box: a static object's per-frame boxes are parts of its
  // cloud and stay inside, however partial the views.
  double dynamic_displacement_m = 0.3;
  // ... or when, in at least dynamic_min_frames frames, at least dynamic_vacated_share of its
  // points that the frame's depth sees (at least 10) lie in front of the measured surface by more
  // than 5 cm + 2 % of their depth: the ray passes through where the object was (free-space
  // evidence; a static surface can only be seen or hidden, never seen through).
  double dynamic_vacated_share = 0.3;
  int dynamic_min_frames = 3;
  // Support completion of the written boxes (support.h): a box's bottom is lowered to the floor
  // (the mode of the heights of support_classes pixels; none in the label set: no floor) or the
  // top of the object below it when the space between was never observed.
  SupportOptions support;
  std::vector<std::string> support_classes = {"floor"};
  // objects.json and the PLYs list objects observed at least this often.
  int min_observations = 2;
  int prefetch_frames = 2;
  bool ascii_ply = false;
  ProgressCallback progress;  // null = LogProgress()

  Status Check() const;
};

struct MapObjectsSummary {
  std::string layout;
  size_t dataset_frames = 0;
  size_t frames_selected = 0;
  size_t frames_used = 0;
  size_t frames_unposed = 0;
  size_t frames_without_labels = 0;
  size_t observations = 0;
  size_t objects = 0;          // written
  size_t objects_removed = 0;  // by existence decay
  size_t tracks = 0;           // confirmed tracks over the run
  size_t dynamic_objects = 0;
  size_t crf_edges = 0, crf_relabelled = 0;  // with cooccurrence: neighbour pairs, objects whose class changed
  std::vector<std::string> classes;  // the object classes used
  // Per frame: "read", "observe" (points, filters), "associate" (association + map update),
  // "track" (Kalman filter step); once: "write".
  std::vector<std::pair<std::string, TimingSummary>> timings;
  double total_s = 0;
  std::vector<std::filesystem::path> outputs;
  std::vector<std::string> warnings;
  std::vector<SkippedFrame> skipped_frames;  // skip_bad_frames: the frames left out
};

Expected<MapObjectsSummary> RunMapObjects(const MapObjectsOptions& options);

}  // namespace semslam::objects
