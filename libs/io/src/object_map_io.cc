#include "semslam/io/object_map_io.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include <nlohmann/json.hpp>

#include "semslam/core/file_util.h"

namespace semslam::io {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr uintmax_t kMaxObjectFileBytes = uintmax_t{64} << 20;

Status ObjectsCheckSize(const fs::path& path, const std::string& what) {
  std::error_code ec;
  if (const uintmax_t size = fs::file_size(path, ec); !ec && size > kMaxObjectFileBytes)
    return InvalidArgument(path.string() + ": " + std::to_string(size) + " bytes, more than " + what + "'s limit of " +
                           std::to_string(kMaxObjectFileBytes) + " bytes");
  return Status::Ok();
}

Expected<Eigen::Vector3d> ObjectsVec3(const json& v, const std::string& where) {
  if (!v.is_array() || v.size() != 3) return InvalidArgument(where + ": expected [x, y, z]");
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) {
    if (!v[i].is_number()) return InvalidArgument(where + ": expected numbers");
    out[i] = v[i].get<double>();
  }
  if (!out.allFinite()) return InvalidArgument(where + ": not finite");
  return out;
}

Expected<double> ObjectsNumber(const json& o, const char* key, const std::string& where, double fallback) {
  if (!o.contains(key)) return fallback;
  if (!o[key].is_number()) return InvalidArgument(where + "." + key + ": expected a number");
  const double v = o[key].get<double>();
  if (!std::isfinite(v)) return InvalidArgument(where + "." + key + ": not finite");
  return v;
}

Expected<std::string> ObjectsString(const json& o, const char* key, const std::string& where) {
  if (!o.contains(key)) return std::string();
  if (!o[key].is_string()) return InvalidArgument(where + "." + key + ": expected a string");
  return o[key].get<std::string>();
}

Status ObjectsReadDistribution(const json& o, const std::string& where, MapObjectRecord* rec) {
  if (!o.contains("distribution")) return Status::Ok();
  const json& d = o["distribution"];
  if (!d.is_object()) return InvalidArgument(where + ".distribution: expected {class: probability}");
  for (const auto& [name, p] : d.items()) {
    if (!p.is_number() || !(p.get<double>() >= 0 && p.get<double>() <= 1))
      return InvalidArgument(where + ".distribution." + name + ": expected a probability in [0, 1]");
    rec->distribution.emplace_back(name, p.get<double>());
  }
  std::stable_sort(rec->distribution.begin(), rec->distribution.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  return Status::Ok();
}

Expected<MapObjectRecord> ObjectsReadRecord(const json& o, const std::string& where, int64_t index) {
  if (!o.is_object()) return InvalidArgument(where + ": expected an object");
  for (const char* key : {"class", "center", "size", "yaw"})
    if (!o.contains(key)) return InvalidArgument(where + ": missing \"" + key + "\"");
  MapObjectRecord rec;
  SEMSLAM_ASSIGN_OR_RETURN(rec.class_name, ObjectsString(o, "class", where));
  SEMSLAM_ASSIGN_OR_RETURN(rec.box.center, ObjectsVec3(o["center"], where + ".center"));
  SEMSLAM_ASSIGN_OR_RETURN(rec.box.size, ObjectsVec3(o["size"], where + ".size"));
  if ((rec.box.size.array() < 0).any()) return InvalidArgument(where + ".size: negative extent");
  SEMSLAM_ASSIGN_OR_RETURN(rec.box.yaw, ObjectsNumber(o, "yaw", where, 0));
  SEMSLAM_ASSIGN_OR_RETURN(const double id, ObjectsNumber(o, "id", where, static_cast<double>(index + 1)));
  SEMSLAM_ASSIGN_OR_RETURN(const double class_id, ObjectsNumber(o, "class_id", where, -1));
  SEMSLAM_ASSIGN_OR_RETURN(rec.score, ObjectsNumber(o, "score", where, 1));
  SEMSLAM_ASSIGN_OR_RETURN(const double points, ObjectsNumber(o, "points", where, 0));
  SEMSLAM_ASSIGN_OR_RETURN(const double observations, ObjectsNumber(o, "observations", where, 0));
  if (id < 1 || id > 9.0e15 || id != std::floor(id)) return InvalidArgument(where + ".id: expected an integer >= 1");
  if (class_id < -1 || class_id > 65535 || class_id != std::floor(class_id))
    return InvalidArgument(where + ".class_id: expected an integer in [-1, 65535]");
  if (!(rec.score >= 0 && rec.score <= 1)) return InvalidArgument(where + ".score: expected a probability in [0, 1]");
  if (points < 0 || points > 9.0e15 || observations < 0 || observations > 9.0e15)
    return InvalidArgument(where + ": \"points\" and \"observations\" must be counts >= 0");
  rec.id = static_cast<int64_t>(id);
  rec.class_id = static_cast<int>(class_id);
  rec.points = static_cast<int64_t>(points);
  rec.observations = static_cast<int64_t>(observations);
  SEMSLAM_ASSIGN_OR_RETURN(rec.first_frame, ObjectsString(o, "first_frame", where));
  SEMSLAM_ASSIGN_OR_RETURN(rec.last_frame, ObjectsString(o, "last_frame", where));
  if (o.contains("dynamic")) {
    if (!o["dynamic"].is_boolean()) return InvalidArgument(where + ".dynamic: expected true or false");
    rec.dynamic = o["dynamic"].get<bool>();
  }
  SEMSLAM_RETURN_IF_ERROR(ObjectsReadDistribution(o, where, &rec));
  return rec;
}

json ObjectsVecJson(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

std::string TrackClassToken(const std::string& name) {
  std::string token = name.empty() ? "unknown" : name;
  for (char& c : token)
    if (std::isspace(static_cast<unsigned char>(c))) c = '_';
  return token;
}

}  // namespace

Expected<ObjectMapFile> ParseObjectMapJson(const std::string& text, const std::string& source) {
  const json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return InvalidArgument(source + ": not valid JSON");
  if (!j.is_object() || !j.contains("objects") || !j["objects"].is_array())
    return InvalidArgument(source + ": expected an object map {\"objects\": [...]}");
  ObjectMapFile map;
  if (j.contains("frame")) {
    if (!j["frame"].is_string()) return InvalidArgument(source + ": \"frame\" must be a string");
    map.frame = j["frame"].get<std::string>();
  }
  if (j.contains("up")) {
    SEMSLAM_ASSIGN_OR_RETURN(map.up, ObjectsVec3(j["up"], source + ": up"));
    // stableNorm: components near the double range (1e271) would overflow the plain norm.
    if (!(map.up.stableNorm() > 1e-9)) return InvalidArgument(source + ": \"up\" must be a non-zero vector");
    // Normalized once: a vector already of unit length (to rounding) is kept bit for bit, so that a
    // written map reads back to the same numbers (normalizing again may move the last bit).
    if (std::abs(map.up.stableNorm() - 1.0) > 1e-12) map.up.stableNormalize();
  }
  int64_t index = 0;
  for (const json& o : j["objects"]) {
    const std::string where = source + ": objects[" + std::to_string(index) + "]";
    SEMSLAM_ASSIGN_OR_RETURN(MapObjectRecord rec, ObjectsReadRecord(o, where, index));
    for (const auto& other : map.objects)
      if (other.id == rec.id) return InvalidArgument(where + ": id " + std::to_string(rec.id) + " is used twice");
    map.objects.push_back(std::move(rec));
    ++index;
  }
  return map;
}

Expected<ObjectMapFile> ReadObjectMapJson(const fs::path& path) {
  SEMSLAM_RETURN_IF_ERROR(ObjectsCheckSize(path, "an object map"));
  SEMSLAM_ASSIGN_OR_RETURN(const std::string text, ReadFileToString(path));
  return ParseObjectMapJson(text, path.string());
}

std::string ObjectMapToJson(const ObjectMapFile& map) {
  json objects = json::array();
  for (const auto& o : map.objects) {
    json dist = json::object();
    for (const auto& [name, p] : o.distribution) dist[name] = p;
    objects.push_back({{"id", o.id},
                       {"class", o.class_name},
                       {"class_id", o.class_id},
                       {"score", o.score},
                       {"distribution", dist},
                       {"center", ObjectsVecJson(o.box.center)},
                       {"size", ObjectsVecJson(o.box.size)},
                       {"yaw", o.box.yaw},
                       {"points", o.points},
                       {"first_frame", o.first_frame},
                       {"last_frame", o.last_frame},
                       {"observations", o.observations},
                       {"dynamic", o.dynamic}});
  }
  const json j = {{"format", "semslam.objects"}, {"version", 1},       {"frame", map.frame},
                  {"up", ObjectsVecJson(map.up)},  {"objects", objects}};
  return j.dump(1) + "\n";
}

Status WriteObjectMapJson(const fs::path& path, const ObjectMapFile& map) {
  for (const auto& o : map.objects)
    if (!o.box.IsValid())
      return InvalidArgument(path.string() + ": object " + std::to_string(o.id) + " has a non-finite or negative box");
  return AtomicWriteString(path, ObjectMapToJson(map));
}

Expected<std::vector<TrackedBox>> ReadTracksTxt(const fs::path& path) {
  SEMSLAM_RETURN_IF_ERROR(ObjectsCheckSize(path, "a tracks file"));
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound(path.string() + ": cannot open");
  std::vector<TrackedBox> tracks;
  std::string raw;
  for (long line_no = 1; std::getline(in, raw); ++line_no) {
    const std::string line = Trim(raw);
    if (line.empty() || line[0] == '#') continue;
    const std::string where = path.string() + ":" + std::to_string(line_no);
    const auto tokens = SplitWhitespace(line);
    if (tokens.size() != 10)
      return InvalidArgument(where + ": expected 10 values (stamp_s track_id class cx cy cz dx dy dz yaw), found " +
                             std::to_string(tokens.size()));
    TrackedBox t;
    t.class_name = tokens[2];
    double v[8];
    const int numeric[8] = {0, 3, 4, 5, 6, 7, 8, 9};
    for (int i = 0; i < 8; ++i)
      if (!ParseDouble(tokens[numeric[i]], &v[i])) return InvalidArgument(where + ": '" + tokens[numeric[i]] + "' is not a finite number");
    if (!ParseInt64(tokens[1], &t.track_id)) return InvalidArgument(where + ": track id '" + tokens[1] + "' is not an integer");
    t.stamp_s = v[0];
    t.box.center = Eigen::Vector3d(v[1], v[2], v[3]);
    t.box.size = Eigen::Vector3d(v[4], v[5], v[6]);
    t.box.yaw = v[7];
    if (!t.box.IsValid()) return InvalidArgument(where + ": negative box size");
    tracks.push_back(std::move(t));
  }
  if (in.bad()) return IoError(path.string() + ": read error");
  return tracks;
}

Status WriteTracksTxt(const fs::path& path, const std::vector<TrackedBox>& tracks) {
  return AtomicWrite(path, [&](std::ostream& out) -> Status {
    out << "# semslam tracks: stamp_s track_id class cx cy cz dx dy dz yaw (world frame, metres, radians)\n";
    out << std::setprecision(9);
    for (const auto& t : tracks) {
      if (!t.box.IsValid() || !std::isfinite(t.stamp_s))
        return InvalidArgument(path.string() + ": track " + std::to_string(t.track_id) + " has a non-finite box");
      out << std::fixed << std::setprecision(6) << t.stamp_s << ' ' << t.track_id << ' ' << TrackClassToken(t.class_name)
          << std::setprecision(5);
      for (int i = 0; i < 3; ++i) out << ' ' << t.box.center[i];
      for (int i = 0; i < 3; ++i) out << ' ' << t.box.size[i];
      out << ' ' << t.box.yaw << '\n';
    }
    return Status::Ok();
  });
}

}  // namespace semslam::io
