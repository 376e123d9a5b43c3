// structure_eval: the geometric structure labeller against the exact labels of synthetic rooms
// (libs/synth, rendered here for each seed), per frame and in total, with optional error images.
//
//   structure_eval [--seeds 1-12] [--frames 10] [--width 320] [--height 240] [--depth_noise]
//                  [--step N] [--planes] [--err_dir DIR] [--work DIR]
//
// Frames are 1 s apart (different views). Scoring (docs/tools/segment.md, "Structure accuracy"),
// over pixels with valid depth:
//   floor+wall recall = truth floor/wall pixels labelled with their class / truth floor/wall pixels
//   precision         = labelled floor/wall/ceiling pixels whose truth is that class / labelled
//                       pixels, where a pixel of another class labelled wall whose exact surface
//                       point lies within 3.5 cm of one of the room's four wall planes is
//                       wall-compatible (pictures, shelf back panels: 1.5-3 cm proud of the wall)
//                       and left out of both counts. Doors and windows (12 cm recessed) are errors.
//   strict precision  = the same with wall-compatible pixels counted as errors.
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "semslam/core/label_set.h"
#include "semslam/datasets/frame_source.h"
#include "semslam/io/image_io.h"
#include "semslam/segmentation/structure_labeller.h"
#include "semslam/synth/synth.h"

namespace fs = std::filesystem;
using namespace semslam;
namespace L = semslam::indoor;

namespace {

struct Counts {
  size_t truth[4] = {0, 0, 0, 0}, found[4] = {0, 0, 0, 0};
  size_t labelled = 0, labelled_right = 0, compatible = 0;
  size_t missed_near_plane = 0;
  size_t false_by_truth[L::kNumClasses] =
      {};  // labelled structure, truth another class (compatible ones included)  // truth floor/wall left unknown
           // although within tolerance of a plane of its class
  void Add(const Counts& c) {
    missed_near_plane += c.missed_near_plane;
    for (int k = 0; k < L::kNumClasses; ++k) false_by_truth[k] += c.false_by_truth[k];
    for (int k = 0; k < 4; ++k) {
      truth[k] += c.truth[k];
      found[k] += c.found[k];
    }
    labelled += c.labelled;
    labelled_right += c.labelled_right;
    compatible += c.compatible;
  }
  double Recall() const {
    const size_t t = truth[L::kFloor] + truth[L::kWall];
    return t ? double(found[L::kFloor] + found[L::kWall]) / t : 1.0;
  }
  double ClassRecall(int c) const { return truth[c] ? double(found[c]) / truth[c] : 1.0; }
  double Precision() const { return labelled ? double(labelled_right) / labelled : 1.0; }
  // Wall-compatible pixels counted as errors too.
  double StrictPrecision() const {
    return labelled + compatible ? double(labelled_right) / (labelled + compatible) : 1.0;
  }
  void Print(const std::string& name) const {
    std::printf(
        "%-28s recall %.4f  floor %.4f (%zu)  wall %.4f (%zu)  ceiling %.4f (%zu)  precision %.4f  compat %zu\n",
        name.c_str(), Recall(), ClassRecall(L::kFloor), truth[L::kFloor], ClassRecall(L::kWall), truth[L::kWall],
        ClassRecall(L::kCeiling), truth[L::kCeiling], Precision(), compatible);
    std::printf("%-28s   strict precision (wall-compatible = error) %.4f; false structure by truth:", "",
                StrictPrecision());
    for (int k = 0; k < L::kNumClasses; ++k)
      if (false_by_truth[k]) std::printf(" %s %zu", IndoorLabelSet().FindById(k)->name.c_str(), false_by_truth[k]);
    std::printf("\n");
    const size_t missed = truth[L::kFloor] + truth[L::kWall] - found[L::kFloor] - found[L::kWall];
    std::printf("%-28s   missed floor/wall %zu, of them within tolerance of a plane of their class %zu\n", "", missed,
                missed_near_plane);
  }
};

bool IsStructure(uint16_t c) { return c == L::kFloor || c == L::kWall || c == L::kCeiling; }
constexpr double kWallCompatibleM = 0.035;

// Distance of a world point to the nearest of the room's four wall planes (x = min / max,
// y = min / max of the ceiling's extent: the room is an axis-aligned box in the world frame).
double WallDistance(const Eigen::AlignedBox3d& room, const Eigen::Vector3d& p) {
  return std::min(std::min(std::abs(p.x() - room.min().x()), std::abs(p.x() - room.max().x())),
                  std::min(std::abs(p.y() - room.min().y()), std::abs(p.y() - room.max().y())));
}

Eigen::Vector3d Backproject(const Camera& cam, int x, int y, double d) {
  return Eigen::Vector3d((x - cam.cx) / cam.fx * d, (y - cam.cy) / cam.fy * d, d);
}

int Fail(const std::string& message, int code) {
  std::cerr << "structure_eval: " << message << "\n";
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  fs::path err_dir, work = fs::temp_directory_path() / "semslam_structure_eval";
  segmentation::StructureOptions so;
  int seed_first = 1, seed_last = 12, frames = 10, width = 320, height = 240;
  bool depth_noise = false, print_planes = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--err_dir") {
      err_dir = next();
    } else if (a == "--work") {
      work = next();
    } else if (a == "--planes") {
      print_planes = true;
    } else if (a == "--depth_noise") {
      depth_noise = true;
    } else if (a == "--step") {
      so.grid_step_px = std::stoi(next());
    } else if (a == "--frames") {
      frames = std::stoi(next());
    } else if (a == "--width") {
      width = std::stoi(next());
    } else if (a == "--height") {
      height = std::stoi(next());
    } else if (a == "--seeds") {
      const std::string v = next();
      const size_t dash = v.find('-');
      seed_first = std::stoi(v.substr(0, dash));
      seed_last = dash == std::string::npos ? seed_first : std::stoi(v.substr(dash + 1));
    } else {
      std::cout << "structure_eval [--seeds A-B] [--frames N] [--width W] [--height H] [--depth_noise] [--step N]\n"
                   "               [--planes] [--err_dir DIR] [--work DIR]\n";
      return a == "--help" || a == "-h" ? 0 : 2;
    }
  }
  Counts all;
  std::vector<double> ms;
  for (int seed = seed_first; seed <= seed_last; ++seed) {
    const std::string tag = "seed" + std::to_string(seed) + (depth_noise ? "_noise" : "");
    // The exact render always (wall distances), the noisy one as the labeller's input.
    synth::SynthOptions o;
    o.frames = frames;
    o.camera_rate_hz = 1.0;
    o.width = width;
    o.height = height;
    o.seed = static_cast<uint64_t>(seed);
    o.progress = SilentProgress();
    const fs::path exact_dir = work / (std::to_string(seed) + "_" + std::to_string(width) + "_exact");
    o.out_dir = exact_dir;
    auto setup = synth::PrepareSynth(o);
    if (!setup.ok()) return Fail(setup.status().ToString(), 2);
    Eigen::AlignedBox3d room;
    for (const auto& obj : setup->scene.objects)
      if (obj.label == L::kCeiling) room = obj.bounds;
    if (room.isEmpty()) return Fail("no ceiling in the synthetic scene", 1);
    if (auto r = synth::RunSynth(o); !r.ok()) return Fail(r.status().ToString(), 1);
    fs::path dir = exact_dir;
    if (depth_noise) {
      dir = work / (std::to_string(seed) + "_" + std::to_string(width) + "_noise");
      o.out_dir = dir;
      o.depth_noise.enabled = true;
      if (auto r = synth::RunSynth(o); !r.ok()) return Fail(r.status().ToString(), 1);
    }
    auto source = datasets::OpenDataset(dir);
    auto exact = datasets::OpenDataset(exact_dir);
    if (!source.ok()) return Fail(source.status().ToString(), 2);
    if (!exact.ok()) return Fail(exact.status().ToString(), 2);
    if (!(*source)->gravity_world()) return Fail(dir.string() + ": no gravity", 2);
    const Eigen::Vector3d g_world = (*source)->gravity_world()->normalized();
    Counts seq;
    for (size_t i = 0; i < (*source)->size(); ++i) {
      datasets::ReadOptions ro;
      ro.imu = false;
      auto frame = (*source)->Read(i, ro);
      auto exact_frame = (*exact)->Read(i, ro);
      if (!frame.ok() || !frame->gt_world_from_cam || !exact_frame.ok())
        return Fail(dir.string() + ": frame " + std::to_string(i) + " unreadable or without GT", 2);
      auto truth = io::ReadLabelPng(dir / "labels" / (frame->name + ".png"));
      if (!truth.ok()) return Fail(truth.status().ToString(), 2);
      const Rigid3d& world_from_cam = *frame->gt_world_from_cam;
      const Eigen::Vector3d g_cam = world_from_cam.rotation.inverse() * g_world;
      const auto t0 = std::chrono::steady_clock::now();
      auto result = segmentation::LabelStructure(frame->depth, frame->camera, g_cam, so);
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      if (!result.ok()) return Fail(result.status().ToString(), 1);
      Counts c;
      const Camera& cam = frame->camera;
      const int W = truth->width(), H = truth->height();
      ColorImage err(2 * W, H, 3, 0);  // colour frame | error image
      for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
          const uint16_t t = truth->at(x, y), l = result->labels.at(x, y);
          std::array<uint8_t, 3> col{0, 0, 0};
          const float d = frame->depth.at(x, y);
          if (d > 0) {
            col = {90, 90, 90};
            if (IsStructure(t)) {
              ++c.truth[t];
              c.found[t] += l == t;
              col = l == t
                        ? std::array<uint8_t, 3>{0, 160, 0}
                        : (l == L::kUnknown ? std::array<uint8_t, 3>{255, 0, 0} : std::array<uint8_t, 3>{255, 0, 255});
              if (l == L::kUnknown && t != L::kCeiling) {
                const Eigen::Vector3d p = Backproject(cam, x, y, d);
                for (const auto& plane : result->planes)
                  if (plane.label == t &&
                      std::abs(plane.normal.dot(p) + plane.offset) < so.plane_distance_m * std::max(1.0, p.z())) {
                    ++c.missed_near_plane;
                    col = {255, 140, 0};
                    break;
                  }
              }
            }
            if (IsStructure(l)) {
              if (l != t) ++c.false_by_truth[t];
              const float de = exact_frame->depth.at(x, y);
              if (l == L::kWall && !IsStructure(t) && de > 0 &&
                  WallDistance(room, world_from_cam * Backproject(cam, x, y, de)) < kWallCompatibleM) {
                ++c.compatible;
                col = {0, 220, 220};
              } else {
                ++c.labelled;
                c.labelled_right += l == t;
                if (!IsStructure(t)) col = {255, 230, 0};
              }
            }
          }
          for (int k = 0; k < 3; ++k) {
            err.at(x + W, y, k) = col[k];
            err.at(x, y, k) = frame->color.empty() ? 0 : frame->color.at(x, y, k);
          }
        }
      char name[64];
      std::snprintf(name, sizeof(name), "frame %zu (%s)", i, frame->name.c_str());
      c.Print("  " + tag + " " + name);
      if (print_planes)
        for (const auto& plane : result->planes)
          std::printf("      plane %d n (%.3f %.3f %.3f) d %.3f support %zu\n", plane.label, plane.normal.x(),
                      plane.normal.y(), plane.normal.z(), plane.offset, plane.support);
      if (!err_dir.empty()) {
        fs::create_directories(err_dir);
        const fs::path p = err_dir / (tag + "_" + std::to_string(i) + ".png");
        if (auto st = io::WriteColorImage(p, err); !st.ok()) std::cerr << st.ToString() << "\n";
      }
      seq.Add(c);
    }
    seq.Print(tag + " total");
    all.Add(seq);
  }
  all.Print("ALL");
  std::sort(ms.begin(), ms.end());
  std::printf("labeller ms per frame: median %.1f  max %.1f  (%zu frames)\n", ms[ms.size() / 2], ms.back(), ms.size());
  return 0;
}
