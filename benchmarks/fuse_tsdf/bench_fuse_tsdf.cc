// Peer benchmark: semslam's TSDF integrators against Open3D 0.16's ScalableTSDFVolume on the same
// decoded frames, same voxel size, truncation and depth range, in one run. Each configuration
// runs in a forked child so that its peak memory is its own. Prints, per configuration, ms per
// frame for integration (median and mean) and for meshing, peak RSS, mesh size, and the meshes'
// agreement with each other and with the raw depth (a GT-free accuracy: distance from back-projected
// depth points of every 20th frame to the mesh surface), then the speed ratios.
// The Open3D / projective pair of each voxel size runs --repeats times, alternating, and the
// ratios are the median over the repeats of the per-repeat ratios of per-frame medians, so that
// load from other processes on a shared machine (which moves both sides of a pair alike) cancels.
// A paired run per voxel size also fuses every frame into both in one process, alternating which
// goes first, and reports the median of the per-frame CPU-time ratios.
//
//   bench_fuse_tsdf [--dataset DIR] [--frames N] [--voxels 0.02,0.01] [--truncation_voxels 4]
//                   [--threads T] [--raycast_frames N] [--repeats R] [--scalar 0|1] [--out DIR]
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

#include <fmt/format.h>
#include <open3d/Open3D.h>
#include <Eigen/Geometry>

#include "semslam/core/file_util.h"
#include "semslam/core/timer.h"
#include "semslam/datasets/frame_source.h"
#include "semslam/io/ply.h"
#include "semslam/mapping/integrator.h"
#include "semslam/mapping/mesher.h"

namespace {

using semslam::Mesh;

using semslam::mapping::IntegratorType;

struct Config {
  std::string method;  // "open3d" or an integrator name
  double voxel = 0.02;
  double trunc = 0.08;
  size_t frames = 600;
  bool use_simd = true;  // false (--scalar 1): the projective integrator's portable loop instead of its AVX2 kernel
};

// Our integrator set up like Open3D's ScalableTSDFVolume: same truncation and depth range, every measurement
// weighed 1, no weight drop-off behind the surface.
semslam::mapping::IntegratorOptions MatchedIntegratorOptions(const Config& cfg, int threads) {
  semslam::mapping::IntegratorOptions io;
  io.truncation_m = cfg.trunc;
  io.min_depth_m = 0.1;
  io.max_depth_m = 4.0;
  io.num_threads = threads;
  io.weighting = semslam::mapping::WeightingMode::kConstant;
  io.weight_dropoff = false;
  io.use_simd = cfg.use_simd;
  return io;
}

// CPU time of the calling thread (exact for single-threaded runs, immune to other processes).
double ThreadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

struct Result {
  double integrate_median_ms = 0, integrate_mean_ms = 0, mesh_ms = 0, decode_mean_ms = 0;
  double integrate_cpu_median_ms = 0, integrate_cpu_mean_ms = 0, mesh_cpu_ms = 0;
  double peak_rss_mb = 0;
  size_t vertices = 0, faces = 0, frames = 0;
  // semslam only: median stage times (ms) and mean per-frame counts.
  double prepare_ms = 0, allocate_ms = 0, update_ms = 0;
  double blocks_touched = 0, blocks_new = 0, voxel_updates = 0;
};

// ---- Nearest surface queries: hash grid over vertices, exact distance to the 1-ring triangles --
class SurfaceIndex {
 public:
  SurfaceIndex(const Mesh& mesh, double cell) : mesh_(mesh), cell_(cell) {
    for (uint32_t i = 0; i < mesh.vertices.size(); ++i) grid_[Key(mesh.vertices[i].cast<double>())].push_back(i);
    ring_.resize(mesh.vertices.size());
    for (uint32_t f = 0; f < mesh.faces.size(); ++f)
      for (uint32_t v : mesh.faces[f]) ring_[v].push_back(f);
  }
  // Distance to the surface near p, capped at `cell` (no vertex within a cell: returns cell).
  double Distance(const Eigen::Vector3d& p) const {
    const Eigen::Vector3i c = Cell(p);
    double best_v = 1e30;
    uint32_t best = UINT32_MAX;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          auto it = grid_.find(Pack(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == grid_.end()) continue;
          for (uint32_t i : it->second) {
            const double d = (mesh_.vertices[i].cast<double>() - p).squaredNorm();
            if (d < best_v) best_v = d, best = i;
          }
        }
    if (best == UINT32_MAX) return cell_;
    double d = std::sqrt(best_v);
    for (uint32_t f : ring_[best]) {
      const auto& t = mesh_.faces[f];
      d = std::min(d, PointTriangle(p, mesh_.vertices[t[0]].cast<double>(), mesh_.vertices[t[1]].cast<double>(),
                                    mesh_.vertices[t[2]].cast<double>()));
    }
    return std::min(d, cell_);
  }

 private:
  Eigen::Vector3i Cell(const Eigen::Vector3d& p) const { return (p / cell_).array().floor().cast<int>(); }
  static uint64_t Pack(const Eigen::Vector3i& c) {
    return (static_cast<uint64_t>(c.x() + (1 << 20)) << 42) | (static_cast<uint64_t>(c.y() + (1 << 20)) << 21) |
           static_cast<uint64_t>(c.z() + (1 << 20));
  }
  uint64_t Key(const Eigen::Vector3d& p) const { return Pack(Cell(p)); }
  // Distance from p to triangle abc (closest point by region tests).
  static double PointTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                              const Eigen::Vector3d& c) {
    const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0 && d2 <= 0) return (p - a).norm();
    const Eigen::Vector3d bp = p - b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0 && d4 <= d3) return (p - b).norm();
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + ab * (d1 / (d1 - d3)))).norm();
    const Eigen::Vector3d cp = p - c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0 && d5 <= d6) return (p - c).norm();
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + ac * (d2 / (d2 - d6)))).norm();
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
      return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).norm();
    const double denom = 1.0 / (va + vb + vc);
    return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
  }
  const Mesh& mesh_;
  double cell_;
  std::unordered_map<uint64_t, std::vector<uint32_t>> grid_;
  std::vector<std::vector<uint32_t>> ring_;
};

struct Agreement {
  double median_mm = 0, mean_mm = 0, within_voxel = 0;
};

Agreement Compare(const std::vector<Eigen::Vector3d>& points, const SurfaceIndex& index, double voxel) {
  std::vector<double> d;
  d.reserve(points.size());
  size_t within = 0;
  for (const auto& p : points) {
    d.push_back(index.Distance(p));
    within += d.back() <= voxel ? 1 : 0;
  }
  Agreement a;
  if (d.empty()) return a;
  std::vector<double> s = d;
  std::nth_element(s.begin(), s.begin() + s.size() / 2, s.end());
  a.median_mm = s[s.size() / 2] * 1e3;
  double sum = 0;
  for (double v : d) sum += v;
  a.mean_mm = sum / d.size() * 1e3;
  a.within_voxel = static_cast<double>(within) / d.size();
  return a;
}

// One frame in Open3D's types (depth in metres as float, 8-bit RGB, pinhole intrinsics, cam_from_world).
struct Open3dFrame {
  std::shared_ptr<open3d::geometry::RGBDImage> rgbd;
  open3d::camera::PinholeCameraIntrinsic intrinsic;
  Eigen::Matrix4d extrinsic;
};

Open3dFrame ToOpen3d(const semslam::RgbdFrame& frame, const semslam::Rigid3d& world_from_cam, double max_depth_m) {
  const int w = frame.depth.width(), h = frame.depth.height();
  open3d::geometry::Image depth, color;
  depth.Prepare(w, h, 1, 4);
  std::memcpy(depth.data_.data(), frame.depth.data(), frame.depth.num_pixels() * 4);
  color.Prepare(w, h, 3, 1);
  std::memcpy(color.data_.data(), frame.color.data(), frame.color.num_pixels() * 3);
  const auto& c = frame.camera;
  return {open3d::geometry::RGBDImage::CreateFromColorAndDepth(color, depth, 1.0, max_depth_m, false),
          open3d::camera::PinholeCameraIntrinsic(w, h, c.fx, c.fy, c.cx, c.cy), world_from_cam.Inverse().ToMatrix()};
}

double CurrentRssMb() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0;
}

// Runs one configuration (in the child), writes the mesh to mesh_path.
Result RunConfig(const Config& cfg, const std::string& dataset, int threads, const std::string& mesh_path) {
  Result r;
  auto source = semslam::datasets::OpenDataset(dataset);
  if (!source.ok()) {
    fmt::print(stderr, "{}\n", source.status().ToString());
    std::exit(2);
  }
  const auto& src = **source;
  const auto& gt = *src.ground_truth();
  const size_t n = std::min(cfg.frames, src.size());
  std::vector<double> integrate_ms, decode_ms, integrate_cpu_ms, prepare_ms, allocate_ms, update_ms;
  semslam::mapping::IntegratorOptions io = MatchedIntegratorOptions(cfg, threads);
  const bool o3d = cfg.method == "open3d";
  if (!o3d) io.type = semslam::mapping::ParseIntegratorType(cfg.method).value();
  semslam::mapping::TsdfIntegrator integrator(io);
  semslam::mapping::TsdfMap map(cfg.voxel);
  open3d::pipelines::integration::ScalableTSDFVolume volume(cfg.voxel, cfg.trunc,
                                                            open3d::pipelines::integration::TSDFVolumeColorType::RGB8);
  for (size_t i = 0; i < n; ++i) {
    semslam::Stopwatch dw;
    auto frame = src.Read(i);
    if (!frame.ok()) {
      fmt::print(stderr, "{}\n", frame.status().ToString());
      std::exit(2);
    }
    decode_ms.push_back(dw.ElapsedMs());
    const auto pose = gt.FindExact(frame->t_ns);
    if (!pose) continue;
    const semslam::Rigid3d world_from_cam = gt.pose(*pose);
    if (o3d) {
      const Open3dFrame f = ToOpen3d(*frame, world_from_cam, io.max_depth_m);
      semslam::Stopwatch iw;
      const double c0 = ThreadCpuMs();
      volume.Integrate(*f.rgbd, f.intrinsic, f.extrinsic);
      integrate_cpu_ms.push_back(ThreadCpuMs() - c0);
      integrate_ms.push_back(iw.ElapsedMs());
    } else {
      semslam::mapping::FrameInput in;
      in.depth = &frame->depth;
      in.color = &frame->color;
      in.camera = frame->camera;
      in.world_from_cam = world_from_cam;
      semslam::Stopwatch iw;
      const double c0 = ThreadCpuMs();
      auto st = integrator.Integrate(in, &map);
      integrate_cpu_ms.push_back(ThreadCpuMs() - c0);
      integrate_ms.push_back(iw.ElapsedMs());
      if (!st.ok()) {
        fmt::print(stderr, "{}\n", st.status().ToString());
        std::exit(1);
      }
      prepare_ms.push_back(st->prepare_ms);
      allocate_ms.push_back(st->allocate_ms);
      update_ms.push_back(st->update_ms);
      r.blocks_touched += st->blocks_touched;
      r.blocks_new += st->blocks_kept_new;
      r.voxel_updates += st->voxel_updates;
    }
  }
  Mesh mesh;
  semslam::Stopwatch mw;
  const double m0 = ThreadCpuMs();
  if (o3d) {
    auto m = volume.ExtractTriangleMesh();
    r.mesh_ms = mw.ElapsedMs();
    r.mesh_cpu_ms = ThreadCpuMs() - m0;
    for (const auto& v : m->vertices_) mesh.vertices.push_back(v.cast<float>());
    for (const auto& t : m->triangles_)
      mesh.faces.push_back({static_cast<uint32_t>(t[0]), static_cast<uint32_t>(t[1]), static_cast<uint32_t>(t[2])});
    for (const auto& c : m->vertex_colors_)
      mesh.colors.push_back({static_cast<uint8_t>(std::clamp(c[0], 0.0, 1.0) * 255 + 0.5),
                             static_cast<uint8_t>(std::clamp(c[1], 0.0, 1.0) * 255 + 0.5),
                             static_cast<uint8_t>(std::clamp(c[2], 0.0, 1.0) * 255 + 0.5)});
  } else {
    semslam::mapping::MesherOptions mo;
    mo.num_threads = threads;
    mesh = semslam::mapping::ExtractMesh(map, mo);
    r.mesh_ms = mw.ElapsedMs();
    r.mesh_cpu_ms = ThreadCpuMs() - m0;
  }
  r.peak_rss_mb = CurrentRssMb();
  const auto isum = semslam::SummarizeDurations(integrate_ms);
  r.integrate_median_ms = isum.median_ms;
  r.integrate_mean_ms = isum.mean_ms;
  r.decode_mean_ms = semslam::SummarizeDurations(decode_ms).mean_ms;
  const auto csum = semslam::SummarizeDurations(integrate_cpu_ms);
  r.integrate_cpu_median_ms = csum.median_ms;
  r.integrate_cpu_mean_ms = csum.mean_ms;
  r.frames = integrate_ms.size();
  if (!o3d && r.frames > 0) {
    r.prepare_ms = semslam::SummarizeDurations(prepare_ms).median_ms;
    r.allocate_ms = semslam::SummarizeDurations(allocate_ms).median_ms;
    r.update_ms = semslam::SummarizeDurations(update_ms).median_ms;
    r.blocks_touched /= r.frames;
    r.blocks_new /= r.frames;
    r.voxel_updates /= r.frames;
  }
  r.vertices = mesh.num_vertices();
  r.faces = mesh.num_faces();
  (void)semslam::io::WritePly(mesh_path, mesh);
  return r;
}

// Paired timing: Open3D and the projective integrator fuse the same decoded frame one after the
// other in one process (the order alternates per frame), so that both see the same machine load.
struct Paired {
  double o3d_cpu_median_ms = 0, ours_cpu_median_ms = 0, ratio_median = 0;
  size_t frames = 0;
};

Paired RunPaired(const Config& cfg, const std::string& dataset, int threads) {
  auto source = semslam::datasets::OpenDataset(dataset);
  if (!source.ok()) std::exit(2);
  const auto& src = **source;
  const auto& gt = *src.ground_truth();
  const semslam::mapping::IntegratorOptions io = MatchedIntegratorOptions(cfg, threads);
  semslam::mapping::TsdfIntegrator integrator(io);
  semslam::mapping::TsdfMap map(cfg.voxel);
  open3d::pipelines::integration::ScalableTSDFVolume volume(cfg.voxel, cfg.trunc,
                                                            open3d::pipelines::integration::TSDFVolumeColorType::RGB8);
  std::vector<double> o3d_ms, ours_ms, ratios;
  for (size_t i = 0; i < std::min(cfg.frames, src.size()); ++i) {
    auto frame = src.Read(i);
    if (!frame.ok()) std::exit(2);
    const auto pose = gt.FindExact(frame->t_ns);
    if (!pose) continue;
    const semslam::Rigid3d world_from_cam = gt.pose(*pose);
    const Open3dFrame f = ToOpen3d(*frame, world_from_cam, io.max_depth_m);
    semslam::mapping::FrameInput in;
    in.depth = &frame->depth;
    in.color = &frame->color;
    in.camera = frame->camera;
    in.world_from_cam = world_from_cam;
    double t_o3d = 0, t_ours = 0;
    for (int side = 0; side < 2; ++side) {
      if ((side == 0) == (i % 2 == 0)) {
        const double c0 = ThreadCpuMs();
        volume.Integrate(*f.rgbd, f.intrinsic, f.extrinsic);
        t_o3d = ThreadCpuMs() - c0;
      } else {
        const double c0 = ThreadCpuMs();
        if (!integrator.Integrate(in, &map).ok()) std::exit(1);
        t_ours = ThreadCpuMs() - c0;
      }
    }
    o3d_ms.push_back(t_o3d);
    ours_ms.push_back(t_ours);
    ratios.push_back(t_o3d / std::max(t_ours, 1e-6));
  }
  Paired r;
  r.frames = ratios.size();
  r.o3d_cpu_median_ms = semslam::SummarizeDurations(o3d_ms).median_ms;
  r.ours_cpu_median_ms = semslam::SummarizeDurations(ours_ms).median_ms;
  r.ratio_median = semslam::SummarizeDurations(ratios).median_ms;
  return r;
}

// Depth points of every `step`-th frame, every 8th pixel, for the GT-free accuracy check.
std::vector<Eigen::Vector3d> DepthPoints(const std::string& dataset, size_t frames, size_t step, double max_depth) {
  std::vector<Eigen::Vector3d> pts;
  auto source = semslam::datasets::OpenDataset(dataset);
  const auto& src = **source;
  const auto& gt = *src.ground_truth();
  semslam::datasets::ReadOptions ro;
  ro.color = false;
  for (size_t i = step / 2; i < std::min(frames, src.size()); i += step) {
    auto f = src.Read(i, ro);
    if (!f.ok()) continue;
    const auto pose = gt.FindExact(f->t_ns);
    if (!pose) continue;
    for (int y = 0; y < f->depth.height(); y += 8)
      for (int x = 0; x < f->depth.width(); x += 8) {
        const float d = f->depth.at(x, y);
        if (!(d > 0.1f && d < max_depth)) continue;
        const auto p = f->camera.Backproject(Eigen::Vector2d(x, y), d);
        if (p) pts.push_back(gt.pose(*pose) * *p);
      }
  }
  return pts;
}

}  // namespace

int main(int argc, char** argv) {
  std::string dataset = "/work/shared/data/7scenes_redkitchen";
  std::string out = "/tmp/semslam_bench_fuse_tsdf";
  size_t frames = 600, raycast_frames = 60, repeats = 3;
  std::vector<double> voxels = {0.02, 0.01};
  double trunc_voxels = 4.0;
  int threads = 0;
  bool use_simd = true;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--dataset")
      dataset = v;
    else if (k == "--frames")
      frames = std::stoul(v);
    else if (k == "--scalar")
      use_simd = v == "0";
    else if (k == "--repeats")
      repeats = std::max<size_t>(1, std::stoul(v));
    else if (k == "--raycast_frames")
      raycast_frames = std::stoul(v);
    else if (k == "--truncation_voxels")
      trunc_voxels = std::stod(v);
    else if (k == "--threads")
      threads = std::stoi(v);
    else if (k == "--out")
      out = v;
    else if (k == "--voxels") {
      voxels.clear();
      for (const auto& s : semslam::SplitString(v, ',')) voxels.push_back(std::stod(s));
    } else {
      fmt::print(stderr, "unknown option {}\n", k);
      return 2;
    }
  }
  std::filesystem::create_directories(out);
  fmt::print("fuse_tsdf peer benchmark: {} ({} frames), truncation {} voxels, depth [0.1, 4] m, threads {}\n", dataset,
             frames, trunc_voxels, threads == 0 ? std::string("all") : std::to_string(threads));
  std::vector<Config> configs;
  for (double v : voxels) {
    for (size_t r = 0; r < repeats; ++r) {
      configs.push_back({"open3d", v, trunc_voxels * v, frames, use_simd});
      configs.push_back({"projective", v, trunc_voxels * v, frames, use_simd});
    }
    if (raycast_frames > 0 && v == voxels.front())
      for (const char* m : {"simple", "merged", "fast"})
        configs.push_back({m, v, trunc_voxels * v, raycast_frames, use_simd});
  }
  std::map<std::string, Result> results;                   // first run of each configuration
  std::map<std::string, std::vector<Result>> all_results;  // every repeat
  for (const Config& c : configs) {
    const std::string tag = fmt::format("{}@{:.0f}mm_{}f", c.method, c.voxel * 1000, c.frames);
    const std::string mesh_path = out + "/" + tag + ".ply";
    int fds[2];
    if (pipe(fds) != 0) return 1;
    const pid_t pid = fork();
    if (pid == 0) {
      close(fds[0]);
      const Result r = RunConfig(c, dataset, threads, mesh_path);
      if (write(fds[1], &r, sizeof(r)) != static_cast<ssize_t>(sizeof(r))) _exit(3);
      _exit(0);
    }
    close(fds[1]);
    Result r;
    const bool got = read(fds[0], &r, sizeof(r)) == static_cast<ssize_t>(sizeof(r));
    close(fds[0]);
    int status = 0;
    waitpid(pid, &status, 0);
    if (!got) {
      fmt::print("{}: failed (status {})\n", tag, status);
      continue;
    }
    if (!results.count(tag)) results[tag] = r;
    all_results[tag].push_back(r);
    fmt::print(
        "{:<26} integrate wall {:7.2f} ms/frame median ({:7.2f} mean), calling-thread CPU {:7.2f} median "
        "({:7.2f} mean) | mesh wall {:7.1f} ms, CPU {:7.1f} ms | peak RSS {:6.1f} MB | {} vertices {} faces | "
        "decode {:.1f} ms/frame\n",
        tag, r.integrate_median_ms, r.integrate_mean_ms, r.integrate_cpu_median_ms, r.integrate_cpu_mean_ms, r.mesh_ms,
        r.mesh_cpu_ms, r.peak_rss_mb, r.vertices, r.faces, r.decode_mean_ms);
    if (c.method != "open3d")
      fmt::print(
          "{:<26} stages (median ms): prepare {:.2f}, block collection {:.2f}, voxel update {:.2f} | per frame: "
          "{:.0f} blocks touched, {:.0f} new, {:.0f} voxel updates\n",
          "", r.prepare_ms, r.allocate_ms, r.update_ms, r.blocks_touched, r.blocks_new, r.voxel_updates);
    std::fflush(stdout);
  }
  // Paired per-frame timing (one process per voxel size, no threads beyond the calling one).
  std::map<double, Paired> paired;
  for (double v : voxels) {
    int fds[2];
    if (pipe(fds) != 0) return 1;
    const pid_t pid = fork();
    if (pid == 0) {
      close(fds[0]);
      const Paired r = RunPaired({"paired", v, trunc_voxels * v, frames, use_simd}, dataset, threads);
      if (write(fds[1], &r, sizeof(r)) != static_cast<ssize_t>(sizeof(r))) _exit(3);
      _exit(0);
    }
    close(fds[1]);
    Paired r;
    const bool got = read(fds[0], &r, sizeof(r)) == static_cast<ssize_t>(sizeof(r));
    close(fds[0]);
    int status = 0;
    waitpid(pid, &status, 0);
    if (!got) continue;
    paired[v] = r;
    fmt::print(
        "paired@{:.0f}mm_{}f: same frames in one process, alternating order: Open3D {:.2f} ms, projective {:.2f} ms "
        "calling-thread CPU per frame (medians), per-frame ratio median {:.2f}x\n",
        v * 1000, r.frames, r.o3d_cpu_median_ms, r.ours_cpu_median_ms, r.ratio_median);
    std::fflush(stdout);
  }
  // Accuracy: mutual agreement and distance of raw depth points to each mesh.
  fmt::print("\nsurface comparison (distances capped at 2 voxels):\n");
  for (double v : voxels) {
    const std::string o_tag = fmt::format("open3d@{:.0f}mm_{}f", v * 1000, frames);
    const auto depth_pts = DepthPoints(dataset, frames, 20, 4.0);
    auto o_mesh = semslam::io::ReadPly(out + "/" + o_tag + ".ply");
    if (!o_mesh.ok()) continue;
    const SurfaceIndex o_index(*o_mesh, 2 * v);
    const Agreement od = Compare(depth_pts, o_index, v);
    fmt::print("{:<28} depth->mesh median {:.2f} mm, mean {:.2f} mm, within 1 voxel {:.1f}% ({} points)\n", o_tag,
               od.median_mm, od.mean_mm, 100 * od.within_voxel, depth_pts.size());
    for (const auto& [tag, r] : results) {
      if (tag == o_tag || tag.find(fmt::format("@{:.0f}mm", v * 1000)) == std::string::npos) continue;
      if (tag.find(fmt::format("_{}f", frames)) == std::string::npos) continue;
      auto mesh = semslam::io::ReadPly(out + "/" + tag + ".ply");
      if (!mesh.ok()) continue;
      const SurfaceIndex index(*mesh, 2 * v);
      const Agreement d = Compare(depth_pts, index, v);
      std::vector<Eigen::Vector3d> ours, theirs;
      for (const auto& p : mesh->vertices) ours.push_back(p.cast<double>());
      for (const auto& p : o_mesh->vertices) theirs.push_back(p.cast<double>());
      const Agreement to_o3d = Compare(ours, o_index, v);    // accuracy w.r.t. Open3D's surface
      const Agreement from_o3d = Compare(theirs, index, v);  // completeness w.r.t. Open3D's surface
      fmt::print("{:<28} depth->mesh median {:.2f} mm, mean {:.2f} mm, within 1 voxel {:.1f}%\n", tag, d.median_mm,
                 d.mean_mm, 100 * d.within_voxel);
      fmt::print(
          "{:<28} vs open3d: ours->o3d median {:.2f} mm ({:.1f}% within 1 voxel), o3d->ours median {:.2f} mm "
          "({:.1f}% within 1 voxel)\n",
          "", to_o3d.median_mm, 100 * to_o3d.within_voxel, from_o3d.median_mm, 100 * from_o3d.within_voxel);
    }
  }
  fmt::print("\nspeed ratios (Open3D integration ms / ours, median per frame):\n");
  for (double v : voxels) {
    const std::string o_tag = fmt::format("open3d@{:.0f}mm_{}f", v * 1000, frames);
    const std::string p_tag = fmt::format("projective@{:.0f}mm_{}f", v * 1000, frames);
    if (!results.count(o_tag) || !results.count(p_tag)) continue;
    const Result& o = results[o_tag];
    const Result& p = results[p_tag];
    const auto& os = all_results[o_tag];
    const auto& ps = all_results[p_tag];
    std::vector<double> cpu_ratios, wall_ratios, o_cpu, p_cpu;
    for (size_t r = 0; r < std::min(os.size(), ps.size()); ++r) {
      cpu_ratios.push_back(os[r].integrate_cpu_median_ms / ps[r].integrate_cpu_median_ms);
      wall_ratios.push_back(os[r].integrate_median_ms / ps[r].integrate_median_ms);
      o_cpu.push_back(os[r].integrate_cpu_median_ms);
      p_cpu.push_back(ps[r].integrate_cpu_median_ms);
    }
    auto median = [](std::vector<double> x) {
      std::sort(x.begin(), x.end());
      return x.empty() ? 0.0 : (x.size() % 2 ? x[x.size() / 2] : 0.5 * (x[x.size() / 2 - 1] + x[x.size() / 2]));
    };
    std::string each;
    for (double x : cpu_ratios) each += fmt::format("{}{:.2f}", each.empty() ? "" : " ", x);
    fmt::print(
        "  {:.0f} mm over {} repeats: integration calling-thread CPU {:.2f}x (median of the per-repeat ratios: {}; "
        "Open3D {:.2f} ms vs ours {:.2f} ms, medians), wall {:.2f}x\n",
        v * 1000, cpu_ratios.size(), median(cpu_ratios), each, median(o_cpu), median(p_cpu), median(wall_ratios));
    if (paired.count(v))
      fmt::print("  {:.0f} mm paired per frame (same process, alternating): {:.2f}x (median of {} per-frame ratios)\n",
                 v * 1000, paired[v].ratio_median, paired[v].frames);
    fmt::print("  {:.0f} mm, first repeat:", v * 1000);
    fmt::print(
        " integration wall {:.2f}x (median), {:.2f}x (mean); calling-thread CPU {:.2f}x (median), "
        "{:.2f}x (mean); meshing wall {:.2f}x, CPU {:.2f}x; peak RSS {:.2f}x less\n",
        o.integrate_median_ms / p.integrate_median_ms, o.integrate_mean_ms / p.integrate_mean_ms,
        o.integrate_cpu_median_ms / p.integrate_cpu_median_ms, o.integrate_cpu_mean_ms / p.integrate_cpu_mean_ms,
        o.mesh_ms / p.mesh_ms, o.mesh_cpu_ms / p.mesh_cpu_ms, o.peak_rss_mb / p.peak_rss_mb);
  }
  return 0;
}
