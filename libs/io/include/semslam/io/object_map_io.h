// The object map's files, one codec for every writer and reader (map_objects writes them, the
// generator writes its ground truth in the same format, eval_objects and view_scene read them;
// docs/formats.md, "Object map"):
//   objects.json  {"format": "semslam.objects", "version": 1, "frame": "world", "up": [0, 0, 1],
//                  "objects": [{"id", "class", "class_id", "score", "distribution", "center",
//                  "size", "yaw", "points", "first_frame", "last_frame", "observations",
//                  "dynamic"}, ...]}
//                 Boxes are OrientedBox3 (core/box3.h): centre and full extents in metres in the
//                 world frame, yaw in radians about "up". Only "class", "center", "size" and "yaw"
//                 are required when reading (a hand-written ground-truth file needs no more).
//   tracks.txt    per-frame tracked boxes, one line per track and frame, '#' comments:
//                 stamp_s track_id class cx cy cz dx dy dz yaw
//                 (class names with spaces are written with '_').
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "semslam/core/box3.h"
#include "semslam/core/status.h"

namespace semslam::io {

struct MapObjectRecord {
  int64_t id = 0;          // unique in the map, > 0
  std::string class_name;  // the most probable class
  int class_id = -1;       // its id in the map's label set (-1: unknown)
  double score = 0;        // probability of class_name, in [0, 1]
  // Class name -> probability, most probable first (empty: unknown).
  std::vector<std::pair<std::string, double>> distribution;
  OrientedBox3 box;
  int64_t points = 0;       // points of the object's cloud
  std::string first_frame;  // names of the first and last frames that observed it
  std::string last_frame;
  int64_t observations = 0;
  bool dynamic = false;  // its tracked centre moved (map_objects --dynamic_*)
};

struct ObjectMapFile {
  std::string frame = "world";
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  // the world's up axis, unit
  std::vector<MapObjectRecord> objects;
};

Expected<ObjectMapFile> ParseObjectMapJson(const std::string& text, const std::string& source);
// Errors name the file; files over 64 MB are refused before they are read.
Expected<ObjectMapFile> ReadObjectMapJson(const std::filesystem::path& path);
std::string ObjectMapToJson(const ObjectMapFile& map);
Status WriteObjectMapJson(const std::filesystem::path& path, const ObjectMapFile& map);  // atomic

struct TrackedBox {
  double stamp_s = 0;
  int64_t track_id = 0;
  std::string class_name;
  OrientedBox3 box;
};

// Errors name the file and line (a non-finite or malformed number, a negative size, a wrong
// token count).
Expected<std::vector<TrackedBox>> ReadTracksTxt(const std::filesystem::path& path);
Status WriteTracksTxt(const std::filesystem::path& path, const std::vector<TrackedBox>& tracks);  // atomic

}  // namespace semslam::io
