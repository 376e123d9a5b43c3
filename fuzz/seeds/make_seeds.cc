// Writes the writer-made seeds of fuzz/corpus/ (fuzz/README.md): small valid files produced by
// semslam's own writers (trajectories in every format, PLY ASCII and binary, COLMAP text and
// binary, calibration.yaml, IMU CSV, the indoor label CSV, the options JSON of every tool) and
// the multi-file inputs built from them. Usage: fuzz_make_seeds OUT_DIR (writes OUT_DIR/<target>/).
// Hand-written seeds (EuRoC sensor.yaml, dataset index files, model configs) live in
// fuzz/corpus/ directly and are not touched.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "semslam/core/label_set.h"
#include "semslam/core/logging.h"
#include "semslam/io/calibration_io.h"
#include "semslam/io/colmap_model.h"
#include "semslam/io/imu_io.h"
#include "semslam/io/ply.h"
#include "semslam/io/trajectory_io.h"
#include "semslam/pipeline/options_codec.h"

namespace fs = std::filesystem;
using namespace semslam;

namespace {

const char kSep[] = "\n@@@@\n";

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void Put(const fs::path& out, const std::string& target, const std::string& name, const std::string& bytes) {
  fs::create_directories(out / target);
  std::ofstream f(out / target / name, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!f) {
    std::fprintf(stderr, "make_seeds: cannot write %s\n", (out / target / name).c_str());
    std::exit(3);
  }
}

void Must(const Status& s) {
  if (!s.ok()) {
    std::fprintf(stderr, "make_seeds: %s\n", s.ToString().c_str());
    std::exit(1);
  }
}

// Stamps N/30 s (frame stamps, so that the pose-per-frame writer takes them too).
Trajectory SmallTrajectory(int n) {
  Trajectory t;
  for (int i = 0; i < n; ++i) {
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d(0.2, 1.0, 0.3).normalized()));
    Must(t.Append(FrameIndexToNs(30 + i), Rigid3d(q, Eigen::Vector3d(0.1 * i, -0.05 * i, 1.5))));
  }
  return t;
}

void TrajectorySeeds(const fs::path& out, const fs::path& tmp) {
  const Trajectory t = SmallTrajectory(4);
  const struct {
    io::TrajectoryFormat format;
    const char* target;
  } formats[] = {{io::TrajectoryFormat::kTum, "trajectory_tum"},
                 {io::TrajectoryFormat::kEuroc, "trajectory_euroc"},
                 {io::TrajectoryFormat::kMatrixLines, "trajectory_matrix_lines"}};
  for (const auto& f : formats) {
    io::TrajectoryWriteOptions o;
    o.format = f.format;
    Must(io::WriteTrajectory(tmp / "t.txt", t, o));
    Put(out, f.target, "writer.txt", Slurp(tmp / "t.txt"));
    Put(out, "trajectory_auto", std::string("writer_") + io::TrajectoryFormatName(f.format) + ".txt",
        Slurp(tmp / "t.txt"));
  }
  io::TrajectoryWriteOptions k;
  k.format = io::TrajectoryFormat::kKitti;
  k.kitti_times = tmp / "times.txt";
  Must(io::WriteTrajectory(tmp / "kitti.txt", t, k));
  Put(out, "trajectory_kitti", "writer_with_times.txt", Slurp(tmp / "kitti.txt") + kSep + Slurp(tmp / "times.txt"));
  Put(out, "trajectory_kitti", "writer_no_times.txt", Slurp(tmp / "kitti.txt"));
  Put(out, "trajectory_auto", "writer_kitti.txt", Slurp(tmp / "kitti.txt"));

  io::TrajectoryWriteOptions p;
  p.format = io::TrajectoryFormat::kPosePerFrame;
  fs::remove_all(tmp / "poses");
  Must(io::WriteTrajectory(tmp / "poses", t, p));
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(tmp / "poses")) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::string joined;
  for (size_t i = 0; i < files.size() && i < 3; ++i) joined += (i ? kSep : "") + Slurp(files[i]);
  Put(out, "pose_per_frame", "writer_three_frames.txt", joined);
  if (!files.empty()) Put(out, "pose_per_frame", "writer_one_frame.txt", Slurp(files[0]));
}

Mesh SmallMesh(bool attributes) {
  Mesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  if (attributes) {
    m.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {1, 0, 0}};
    m.colors = {{{255, 0, 0}}, {{0, 255, 0}}, {{0, 0, 255}}, {{9, 9, 9}}};
    m.labels = {1, 2, 3, 4};
    m.instances = {7, 7, 8, 8};
    m.confidences = {0.5f, 1.0f, 0.25f, 0.f};
    m.faces = {{{0, 1, 2}}, {{0, 2, 3}}};
    m.face_labels = {1, 2};
  } else {
    m.faces = {{{0, 1, 2}}};
  }
  return m;
}

void PlySeeds(const fs::path& out, const fs::path& tmp) {
  for (bool attributes : {false, true}) {
    for (io::PlyEncoding e : {io::PlyEncoding::kAscii, io::PlyEncoding::kBinaryLittleEndian}) {
      io::PlyWriteOptions o;
      o.encoding = e;
      Must(io::WritePly(tmp / "m.ply", SmallMesh(attributes), o));
      Put(out, "ply",
          std::string("writer_") + (e == io::PlyEncoding::kAscii ? "ascii" : "binary") +
              (attributes ? "_attributes" : "_plain") + ".ply",
          Slurp(tmp / "m.ply"));
    }
  }
  Mesh cloud = SmallMesh(true);
  cloud.faces.clear();
  cloud.face_labels.clear();
  Must(io::WritePly(tmp / "c.ply", cloud, {}));
  Put(out, "ply", "writer_binary_point_cloud.ply", Slurp(tmp / "c.ply"));
}

io::ColmapModel SmallColmapModel() {
  io::ColmapModel m;
  io::ColmapCamera c;
  c.camera_id = 1;
  c.model = "PINHOLE";
  c.width = 640;
  c.height = 480;
  c.params = {525, 525, 319.5, 239.5};
  m.cameras[1] = c;
  io::ColmapCamera r = c;
  r.camera_id = 2;
  r.model = "SIMPLE_RADIAL";
  r.params = {500, 320, 240, 0.01};
  m.cameras[2] = r;
  for (uint32_t id = 1; id <= 2; ++id) {
    io::ColmapImage im;
    im.image_id = id;
    im.camera_id = id;
    im.name = "frame" + std::to_string(id) + ".png";
    im.cam_from_world = Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.1 * id, 0, 0));
    im.points2d = {{10.5, 20.25}, {100, 200}};
    im.point3d_ids = {1, -1};
    m.images[id] = im;
  }
  io::ColmapPoint3D p;
  p.point3d_id = 1;
  p.xyz = {0.5, 0.25, 2.0};
  p.rgb = {10, 20, 30};
  p.error = 0.5;
  p.track = {{1, 0}, {2, 0}};
  m.points3d[1] = p;
  return m;
}

void ColmapSeeds(const fs::path& out, const fs::path& tmp) {
  for (bool binary : {false, true}) {
    const fs::path dir = tmp / (binary ? "colmap_bin" : "colmap_txt");
    fs::remove_all(dir);
    fs::create_directories(dir);
    Must(io::WriteColmapModel(dir, SmallColmapModel(), binary));
    const std::string ext = binary ? ".bin" : ".txt";
    Put(out, binary ? "colmap_binary" : "colmap_text", "writer_model" + ext,
        Slurp(dir / ("cameras" + ext)) + kSep + Slurp(dir / ("images" + ext)) + kSep + Slurp(dir / ("points3D" + ext)));
  }
}

void CalibrationAndImuSeeds(const fs::path& out, const fs::path& tmp) {
  io::Calibration c;
  c.camera = Camera::Pinhole(640, 480, 525, 525, 319.5, 239.5);
  Must(io::WriteCalibrationYaml(tmp / "calibration.yaml", c));
  Put(out, "calibration_yaml", "writer_camera_only.yaml", Slurp(tmp / "calibration.yaml"));
  c.imu_from_cam = Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())), {0.01, 0.02, 0.03});
  c.imu_noise = ImuNoise{};
  c.camera_rate_hz = 30;
  c.imu_rate_hz = 200;
  Must(io::WriteCalibrationYaml(tmp / "calibration.yaml", c));
  Put(out, "calibration_yaml", "writer_with_imu.yaml", Slurp(tmp / "calibration.yaml"));

  ImuSamples s;
  for (int i = 0; i < 4; ++i) {
    ImuSample x;
    x.t_ns = 1403715273262142976 + int64_t{5000000} * i;
    x.gyro_rad_s = {0.01 * i, -0.02, 0.03};
    x.accel_m_s2 = {9.81, 0.1 * i, -0.2};
    s.push_back(x);
  }
  Must(io::WriteImuCsv(tmp / "imu.csv", s));
  Put(out, "imu_csv", "writer.csv", Slurp(tmp / "imu.csv"));
}

template <typename Options>
void ConfigSeed(const fs::path& out, int selector, const char* name) {
  const std::string json = pipeline::OptionsToJson(Options{});
  Put(out, "config_loader", std::string("defaults_") + name + ".json", std::string(1, static_cast<char>('0' + selector)) + json);
}

void ConfigSeeds(const fs::path& out) {
  // '0' + k is 48 + k, so the target's "first byte modulo 10" reads selector (8 + k) % 10.
  ConfigSeed<mapping::FuseTsdfOptions>(out, 2, "fuse_tsdf");
  ConfigSeed<segmentation::SegmentRunOptions>(out, 3, "segment");
  ConfigSeed<vio::VioRunOptions>(out, 4, "vio_run");
  ConfigSeed<eval::EvalAteOptions>(out, 5, "eval_ate");
  ConfigSeed<eval::CompareOptions>(out, 6, "compare");
  ConfigSeed<eval::EvalCompletenessOptions>(out, 7, "eval_completeness");
  ConfigSeed<datasets::OpenOptions>(out, 8, "open_dataset");
  ConfigSeed<datasets::SummaryOptions>(out, 9, "dataset_info");
  ConfigSeed<datasets::ConvertOptions>(out, 0, "dataset_convert");
  ConfigSeed<synth::SynthOptions>(out, 1, "synth");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_seeds OUT_DIR\n");
    return 2;
  }
  (void)SetLogLevel("warn");
  const fs::path out = argv[1];
  const fs::path tmp = out / ".make_seeds_tmp";
  fs::create_directories(tmp);
  TrajectorySeeds(out, tmp);
  PlySeeds(out, tmp);
  ColmapSeeds(out, tmp);
  CalibrationAndImuSeeds(out, tmp);
  Put(out, "label_csv", "writer_indoor.csv", IndoorLabelSet().ToCsv());
  ConfigSeeds(out);
  fs::remove_all(tmp);
  std::printf("make_seeds: wrote the writer-made seeds into %s\n", out.c_str());
  return 0;
}
