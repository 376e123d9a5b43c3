#include "synth_objects.h"

#include <algorithm>
#include <cmath>

#include "semslam/io/object_map_io.h"
#include "semslam/synth/synth.h"

namespace semslam::synth::internal {

namespace L = semslam::indoor;

bool IsGroundTruthObjectClass(uint16_t label) {
  switch (label) {
    case L::kUnknown:
    case L::kFloor:
    case L::kWall:
    case L::kCeiling:
    case L::kWindow:
    case L::kDoor:
    case L::kPicture:
      return false;
    default:
      return true;
  }
}

int64_t GroundTruthMinPixels(const Camera& camera) {
  const double area = static_cast<double>(camera.width) * static_cast<double>(camera.height);
  return std::max<int64_t>(1, std::llround(200.0 * area / (640.0 * 480.0)));
}

std::vector<uint32_t> CountInstancePixels(const LabelImage& instances, size_t num_objects) {
  std::vector<uint32_t> counts(num_objects + 1, 0);
  for (const uint16_t v : instances.buffer())
    if (v <= num_objects) ++counts[v];
  return counts;
}

Status WriteObjectGroundTruth(const std::filesystem::path& dir, const Scene& scene, const LabelSet& labels,
                              const std::vector<int64_t>& stamps_ns,
                              const std::vector<std::vector<uint32_t>>& pixels, int64_t min_pixels,
                              const std::map<uint32_t, std::vector<OrientedBox3>>& moving) {
  io::ObjectMapFile map;
  std::vector<io::TrackedBox> tracks;
  std::vector<io::MapObjectRecord> records(scene.objects.size());
  for (size_t k = 0; k < scene.objects.size(); ++k) {
    const SceneObject& o = scene.objects[k];
    io::MapObjectRecord& r = records[k];
    const LabelInfo* info = labels.FindById(o.label);
    r.id = o.instance;
    r.class_name = info != nullptr ? info->name : o.name;
    r.class_id = o.label;
    r.score = 1.0;
    r.distribution = {{r.class_name, 1.0}};
    r.box = o.box;
    r.dynamic = moving.count(o.instance) > 0;
  }
  for (size_t i = 0; i < stamps_ns.size(); ++i) {
    for (size_t k = 0; k < scene.objects.size(); ++k) {
      const SceneObject& o = scene.objects[k];
      if (!IsGroundTruthObjectClass(o.label) || o.instance >= pixels[i].size()) continue;
      const int64_t n = pixels[i][o.instance];
      if (n < min_pixels) continue;
      io::MapObjectRecord& r = records[k];
      const auto it = moving.find(o.instance);
      const OrientedBox3& box = it != moving.end() ? it->second[i] : o.box;
      if (r.observations == 0) r.first_frame = StampName(stamps_ns[i]), r.box = box;
      r.last_frame = StampName(stamps_ns[i]);
      ++r.observations;
      r.points += n;  // pixels over the frames it is visible in
      tracks.push_back({static_cast<double>(stamps_ns[i]) * 1e-9, o.instance, r.class_name, box});
    }
  }
  for (const io::MapObjectRecord& r : records)
    if (r.observations > 0) map.objects.push_back(r);
  SEMSLAM_RETURN_IF_ERROR(io::WriteObjectMapJson(dir / "gt_objects.json", map));
  return io::WriteTracksTxt(dir / "gt_tracks.txt", tracks);
}

}  // namespace semslam::synth::internal
