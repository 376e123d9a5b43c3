// Measures a map_objects result on a generated sequence against the generator's scene (by hand,
// not a test; eval_objects is the metrics tool): per scene object of an object class seen in at
// least 2 frames (>= 100 pixels), whether one map object of its class has its centre inside the
// object's exact geometry box, the centre error and IoU of that box, and the class accuracy (the
// class of the map object whose centre is closest, within 0.3 m). Objects seen whole (IoU of the
// box of their visible exact-depth points and their geometry box >= 0.8) are reported apart.
//   measure_map_objects SYNTH_DIR OBJECTS_JSON
#include <cstdio>
#include <map>
#include <set>

#include "semslam/core/label_set.h"
#include "semslam/datasets/frame_source.h"
#include "semslam/io/object_map_io.h"
#include "semslam/io/ply.h"
#include "semslam/io/segmentation_folder.h"
#include "semslam/objects/box_fit.h"

int main(int argc, char** argv) {
  using namespace semslam;
  if (argc != 3) {
    std::fprintf(stderr, "usage: measure_map_objects SYNTH_DIR OBJECTS_JSON\n");
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  auto mesh = io::ReadPly(dir / "scene_mesh.ply");
  auto map = io::ReadObjectMapJson(argv[2]);
  auto folder = io::SegmentationFolderReader::Open(dir);
  auto source = datasets::OpenDataset(dir);
  if (!mesh.ok() || !map.ok() || !folder.ok() || !source.ok()) {
    std::fprintf(stderr, "cannot read the inputs\n");
    return 2;
  }
  const LabelSet set = IndoorLabelSet();
  const std::set<uint16_t> structure = {indoor::kUnknown, indoor::kFloor, indoor::kWall, indoor::kCeiling};
  std::map<uint32_t, std::vector<Eigen::Vector3f>> geometry, visible;
  std::map<uint32_t, uint16_t> label;
  for (size_t v = 0; v < mesh->num_vertices(); ++v) {
    if (structure.count(mesh->labels[v]) || mesh->instances[v] == 0) continue;
    geometry[mesh->instances[v]].push_back(mesh->vertices[v]);
    label[mesh->instances[v]] = mesh->labels[v];
  }
  std::map<uint32_t, size_t> frames_seen;
  for (size_t i = 0; i < (*source)->size(); ++i) {
    auto frame = (*source)->Read(i);
    auto img = folder->ReadInstances(frame->name);
    if (!frame.ok() || !img.ok() || !frame->gt_world_from_cam) continue;
    std::map<uint32_t, size_t> pixels;
    for (int y = 0; y < img->height(); ++y)
      for (int x = 0; x < img->width(); ++x) {
        const uint16_t inst = img->at(x, y);
        const float d = frame->depth.at(x, y);
        if (!geometry.count(inst) || !(d > 0)) continue;
        ++pixels[inst];
        if (auto p = frame->camera.Backproject(Eigen::Vector2d(x, y), d))
          visible[inst].push_back((*frame->gt_world_from_cam * *p).cast<float>());
      }
    for (const auto& [inst, n] : pixels) frames_seen[inst] += n >= 100;
  }
  size_t in_view = 0, found = 0, class_ok = 0, whole = 0, whole_found = 0;
  double err_sum = 0, whole_err_sum = 0, whole_iou_sum = 0;
  for (const auto& [inst, pts] : geometry) {
    if (frames_seen[inst] < 2) continue;
    ++in_view;
    const OrientedBox3 box = objects::FitGravityAlignedBox(pts);
    const double completeness = BoxIoU(objects::FitGravityAlignedBox(visible[inst]), box);
    const std::string name = set.FindById(label[inst]) ? set.FindById(label[inst])->name : "?";
    const io::MapObjectRecord* hit = nullptr;
    size_t hits = 0;
    const io::MapObjectRecord* nearest = nullptr;
    double nearest_d = 0.3;
    for (const auto& r : map->objects) {
      const Eigen::Vector3d d = r.box.center - box.center;
      if (d.norm() < nearest_d) nearest_d = d.norm(), nearest = &r;
      const Eigen::Vector2d local = Eigen::Rotation2Dd(-box.yaw) * d.head<2>();
      if (r.class_name == name && std::abs(local.x()) < box.size.x() / 2 && std::abs(local.y()) < box.size.y() / 2 &&
          std::abs(d.z()) < box.size.z() / 2)
        hit = &r, ++hits;
    }
    class_ok += nearest != nullptr && nearest->class_name == name;
    const bool ok = hits == 1;
    found += ok;
    const double err = ok ? (hit->box.center - box.center).norm() : 0, iou = ok ? BoxIoU(hit->box, box) : 0;
    if (ok) err_sum += err;
    if (completeness >= 0.8) {
      ++whole;
      whole_found += ok;
      if (ok) whole_err_sum += err, whole_iou_sum += iou;
    }
    std::printf("%-14s inst %3u frames %3zu completeness %.2f: %zu map objects%s", name.c_str(), inst,
                frames_seen[inst], completeness, hits, ok ? "" : "\n");
    if (ok) std::printf(", centre error %.3f m, IoU %.2f, yaw error %.1f deg\n", err, iou,
                        BoxYawError(hit->box.yaw, box.yaw) * 180 / M_PI);
  }
  std::printf("\nobjects in view %zu, found once %zu, class accuracy (nearest map object within 0.3 m) %zu/%zu, "
              "mean centre error %.3f m\n", in_view, found, class_ok, in_view, found ? err_sum / found : 0.0);
  std::printf("seen whole %zu, found %zu, mean centre error %.3f m, mean IoU %.2f; map objects written %zu\n", whole,
              whole_found, whole_found ? whole_err_sum / whole_found : 0.0,
              whole_found ? whole_iou_sum / whole_found : 0.0, map->objects.size());
  return 0;
}
