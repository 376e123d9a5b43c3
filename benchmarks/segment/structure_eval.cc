// structure_eval: the geometric structure labeller against the exact labels of synthetic
// sequences (`dataset synth` outputs), per frame and in total, with optional error images.
//
//   structure_eval [--err_dir DIR] [--step N] SYNTH_DIR...
//
// Scoring (docs/tools/segment.md, "Structure accuracy"): over pixels with valid depth,
//   floor+wall recall    = truth floor/wall pixels labelled with their class / truth floor/wall pixels
//   precision            = labelled floor/wall/ceiling pixels whose truth is that class / labelled pixels,
//                          where picture pixels labelled wall are wall-compatible (pictures hang 1.5-3 cm
//                          proud of the wall, within depth noise) and left out of both counts; doors and
//                          windows (12 cm recessed in their reveals) count as errors. Strict precision
//                          counts the pictures as errors too.
// Error images (RGB, one per frame): green = structure right, red = truth structure missed (unknown;
// orange: although within the inlier distance of a found plane of its class),
// magenta = truth structure given another structure class, yellow = non-structure labelled
// structure, cyan = picture labelled wall, grey = other pixels, black = no depth;
// the colour frame on the left.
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

namespace fs = std::filesystem;
using namespace semslam;
namespace L = semslam::indoor;

namespace {

struct Counts {
  size_t truth[4] = {0, 0, 0, 0}, found[4] = {0, 0, 0, 0};
  size_t labelled = 0, labelled_right = 0, compatible = 0;
  size_t missed_near_plane = 0;
  size_t false_by_truth[L::kNumClasses] = {};  // labelled structure, truth another class (compatible ones included)  // truth floor/wall left unknown although within tolerance of a plane of its class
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
  // Picture pixels labelled wall counted as errors too.
  double StrictPrecision() const {
    return labelled + compatible ? double(labelled_right) / (labelled + compatible) : 1.0;
  }
  void Print(const std::string& name) const {
    std::printf("%-28s recall %.4f  floor %.4f (%zu)  wall %.4f (%zu)  ceiling %.4f (%zu)  precision %.4f  compat %zu\n",
                name.c_str(), Recall(), ClassRecall(L::kFloor), truth[L::kFloor], ClassRecall(L::kWall),
                truth[L::kWall], ClassRecall(L::kCeiling), truth[L::kCeiling], Precision(), compatible);
    std::printf("%-28s   strict precision (pictures labelled wall = error too) %.4f; false structure by truth:",
                "", StrictPrecision());
    for (int k = 0; k < L::kNumClasses; ++k)
      if (false_by_truth[k]) std::printf(" %s %zu", IndoorLabelSet().FindById(k)->name.c_str(), false_by_truth[k]);
    std::printf("\n");
    const size_t missed = truth[L::kFloor] + truth[L::kWall] - found[L::kFloor] - found[L::kWall];
    std::printf("%-28s   missed floor/wall %zu, of them within tolerance of a plane of their class %zu\n", "",
                missed, missed_near_plane);
  }
};

bool IsStructure(uint16_t c) { return c == L::kFloor || c == L::kWall || c == L::kCeiling; }
// Pictures hang 1.5-3 cm proud of the wall: within the depth noise and the inlier distance.
bool InWall(uint16_t c) { return c == L::kPicture; }

}  // namespace

int main(int argc, char** argv) {
  fs::path err_dir;
  segmentation::StructureOptions so;
  std::vector<fs::path> dirs;
  bool print_planes = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--err_dir" && i + 1 < argc) {
      err_dir = argv[++i];
    } else if (a == "--planes") {
      print_planes = true;
    } else if (a == "--step" && i + 1 < argc) {
      so.grid_step_px = std::stoi(argv[++i]);
    } else if (a == "--help" || a == "-h") {
      std::cout << "structure_eval [--err_dir DIR] [--step N] SYNTH_DIR...\n";
      return 0;
    } else {
      dirs.emplace_back(a);
    }
  }
  if (dirs.empty()) {
    std::cerr << "structure_eval: no synth folder given\n";
    return 2;
  }
  Counts all;
  std::vector<double> ms;
  for (const fs::path& dir : dirs) {
    auto source = datasets::OpenDataset(dir);
    if (!source.ok()) {
      std::cerr << source.status().ToString() << "\n";
      return 2;
    }
    if (!(*source)->gravity_world()) {
      std::cerr << dir << ": no gravity\n";
      return 2;
    }
    const Eigen::Vector3d g_world = (*source)->gravity_world()->normalized();
    Counts seq;
    for (size_t i = 0; i < (*source)->size(); ++i) {
      datasets::ReadOptions ro;
      ro.imu = false;
      auto frame = (*source)->Read(i, ro);
      if (!frame.ok() || !frame->gt_world_from_cam) {
        std::cerr << dir << ": frame " << i << " unreadable or without GT\n";
        return 2;
      }
      auto truth = io::ReadLabelPng(dir / "labels" / (frame->name + ".png"));
      if (!truth.ok()) {
        std::cerr << truth.status().ToString() << "\n";
        return 2;
      }
      const Eigen::Vector3d g_cam = frame->gt_world_from_cam->rotation.inverse() * g_world;
      const auto t0 = std::chrono::steady_clock::now();
      auto result = segmentation::LabelStructure(frame->depth, frame->camera, g_cam, so);
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      if (!result.ok()) {
        std::cerr << result.status().ToString() << "\n";
        return 1;
      }
      Counts c;
      const int W = truth->width(), H = truth->height();
      ColorImage err(2 * W, H, 3, 0);  // colour frame | error image
      for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
          const uint16_t t = truth->at(x, y), l = result->labels.at(x, y);
          std::array<uint8_t, 3> col{0, 0, 0};
          if (frame->depth.at(x, y) > 0) {
            col = {90, 90, 90};
            if (IsStructure(t)) {
              ++c.truth[t];
              c.found[t] += l == t;
              if (l == L::kUnknown && t != L::kCeiling) {
                const float d = frame->depth.at(x, y);
                const Eigen::Vector3d p((x - frame->camera.cx) / frame->camera.fx * d,
                                        (y - frame->camera.cy) / frame->camera.fy * d, d);
                for (const auto& plane : result->planes)
                  if (plane.label == t &&
                      std::abs(plane.normal.dot(p) + plane.offset) < so.plane_distance_m * std::max(1.0, p.z())) {
                    ++c.missed_near_plane;
                    col = {255, 140, 0};
                    break;
                  }
              }
              col = l == t ? std::array<uint8_t, 3>{0, 160, 0}
                           : (l == L::kUnknown ? std::array<uint8_t, 3>{255, 0, 0} : std::array<uint8_t, 3>{255, 0, 255});
            }
            if (IsStructure(l)) {
              if (l != t) ++c.false_by_truth[t];
              if (InWall(t) && l == L::kWall) {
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
      c.Print("  " + dir.filename().string() + " " + name);
      if (print_planes)
        for (const auto& plane : result->planes)
          std::printf("      plane %d n (%.3f %.3f %.3f) d %.3f support %zu\n", plane.label, plane.normal.x(),
                      plane.normal.y(), plane.normal.z(), plane.offset, plane.support);
      if (!err_dir.empty()) {
        fs::create_directories(err_dir);
        const fs::path p = err_dir / (dir.filename().string() + "_" + std::to_string(i) + ".png");
        if (auto st = io::WriteColorImage(p, err); !st.ok()) std::cerr << st.ToString() << "\n";
      }
      seq.Add(c);
    }
    seq.Print(dir.filename().string() + " total");
    all.Add(seq);
  }
  all.Print("ALL");
  std::sort(ms.begin(), ms.end());
  std::printf("labeller ms per frame: median %.1f  max %.1f  (%zu frames)\n", ms[ms.size() / 2], ms.back(), ms.size());
  return 0;
}
