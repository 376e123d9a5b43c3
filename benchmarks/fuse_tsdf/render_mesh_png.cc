// Renders a PLY mesh or point cloud to a PNG with synth::RenderMesh (the synthetic-data
// rasterizer: z-buffer, per-vertex colour with a head-light Lambert shade), for the pictures in
// docs/ (docs/tools/fuse_tsdf.md, "Pictures of meshes").
//   render_mesh_png MESH.ply OUT.png [width height] [azimuth_deg elevation_deg] [zoom]
//                   [--up auto|x|y|z|-x|-y|-z] [--color_by vertex|label] [--label_set labels.csv]
//                   [--point_size_px N] [--voxel_m EDGE] [--boxes objects.json] [--box_edge_m E]
// The camera looks at the centre of the mesh's bounds from the given direction (azimuth about the
// up axis, elevation above the horizontal plane), with a 45 degree vertical field of view that
// fits the bounding sphere (zoom > 1 moves closer). --up auto (the default) takes the up axis from
// the floor class when the mesh has labels (up points from the floor to the centroid), else from
// the area-weighted face normals (a fused mesh's faces look at the free space its camera saw, so
// the floor's normals dominate along up), else the axis most face area is perpendicular to (a
// closed room), else -y (the camera convention of RGB-D datasets).
// --color_by label colours vertices by class (--label_set CSV id,name,r,g,b, default the
// labels.csv beside the PLY, else the indoor set; unknown in neutral grey) and draws a legend of the classes present. A PLY without faces
// (eval_completeness's coloured point clouds) is drawn as splats of --point_size_px pixels, or with
// --voxel_m as cubes of that edge centred on each point (occupied octree voxels, octovis-style).
// --boxes draws the boxes of an object map (map_objects' objects.json, io/object_map_io.h) over the
// mesh: every box edge as a square rod of --box_edge_m (default 1/300 of the scene's diagonal), in
// its class's colour of the indoor label set (unknown classes red).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include "semslam/core/label_set.h"
#include "semslam/io/image_io.h"
#include "semslam/io/object_map_io.h"
#include "semslam/io/ply.h"
#include "semslam/synth/renderer.h"

namespace {

constexpr std::array<uint8_t, 3> kUnknownGrey{160, 160, 160};

struct RenderArgs {
  std::vector<std::string> positional;
  std::string up = "auto";
  std::string color_by = "vertex";
  std::string label_set;
  int point_size_px = 3;
  double voxel_m = 0;  // > 0: a point cloud is drawn as cubes of this edge (octovis-style voxels)
  std::string boxes;   // objects.json whose boxes are drawn over the mesh
  double box_edge_m = 0;  // rod width of the box edges (0: 1/300 of the scene's diagonal)
};

bool ParseArgs(int argc, char** argv, RenderArgs* a, std::string* error) {
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    if (s.rfind("--", 0) != 0) {
      a->positional.push_back(s);
      continue;
    }
    if (i + 1 >= argc) return *error = s + " needs a value", false;
    const std::string v = argv[++i];
    if (s == "--up") a->up = v;
    else if (s == "--color_by") a->color_by = v;
    else if (s == "--label_set") a->label_set = v;
    else if (s == "--point_size_px") a->point_size_px = std::atoi(v.c_str());
    else if (s == "--voxel_m") a->voxel_m = std::atof(v.c_str());
    else if (s == "--boxes") a->boxes = v;
    else if (s == "--box_edge_m") a->box_edge_m = std::atof(v.c_str());
    else return *error = "unknown option " + s, false;
  }
  if (a->positional.size() < 2) return *error = "MESH.ply and OUT.png are required", false;
  if (a->color_by != "vertex" && a->color_by != "label")
    return *error = "--color_by must be vertex or label, got '" + a->color_by + "'", false;
  if (a->point_size_px < 1) return *error = "--point_size_px must be >= 1", false;
  if (!(a->voxel_m >= 0)) return *error = "--voxel_m must be >= 0", false;
  if (!(a->box_edge_m >= 0)) return *error = "--box_edge_m must be >= 0", false;
  return true;
}

// "x", "-y", ... as a unit vector; false when not an axis name.
bool AxisFromName(const std::string& name, Eigen::Vector3d* axis) {
  const bool neg = !name.empty() && name[0] == '-';
  const std::string n = neg || (!name.empty() && name[0] == '+') ? name.substr(1) : name;
  if (n.size() != 1 || n[0] < 'x' || n[0] > 'z') return false;
  *axis = Eigen::Vector3d::Unit(n[0] - 'x') * (neg ? -1.0 : 1.0);
  return true;
}

std::string AxisName(const Eigen::Vector3d& up) {
  int k = 0;
  up.cwiseAbs().maxCoeff(&k);
  return std::string(up(k) < 0 ? "-" : "+") + static_cast<char>('x' + k);
}

// The dominant axis of v, with its sign.
Eigen::Vector3d DominantAxis(const Eigen::Vector3d& v) {
  int k = 0;
  v.cwiseAbs().maxCoeff(&k);
  return Eigen::Vector3d::Unit(k) * (v(k) < 0 ? -1.0 : 1.0);
}

// --up auto: from the floor class (the normal of its best-fit plane, towards the centroid), else
// the face normals, else -y; `why` says which.
Eigen::Vector3d AutoUp(const semslam::Mesh& mesh, std::string* why) {
  Eigen::Vector3d all = Eigen::Vector3d::Zero(), floor = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> floor_points;
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    all += mesh.vertices[i].cast<double>();
    if (i < mesh.labels.size() && mesh.labels[i] == semslam::indoor::kFloor) {
      floor_points.push_back(mesh.vertices[i].cast<double>());
      floor += floor_points.back();
    }
  }
  if (floor_points.size() >= 3 && floor_points.size() * 100 >= mesh.vertices.size() &&
      floor_points.size() < mesh.vertices.size()) {
    floor /= static_cast<double>(floor_points.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& p : floor_points) cov += (p - floor) * (p - floor).transpose();
    const Eigen::Vector3d normal = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
    const Eigen::Vector3d to_centroid = all / static_cast<double>(mesh.vertices.size()) - floor;
    if (std::abs(normal.dot(to_centroid)) > 1e-9)
      return *why = "the floor class's plane, facing the centroid", DominantAxis(normal * normal.dot(to_centroid));
  }
  Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero();
  double area = 0;
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>(), b = mesh.vertices[f[1]].cast<double>(),
                          c = mesh.vertices[f[2]].cast<double>();
    const Eigen::Vector3d n = (b - a).cross(c - a);  // 2 x area, along the face normal
    normal_sum += n;
    area += n.norm();
  }
  if (area > 0 && normal_sum.norm() > 0.05 * area) return *why = "the area-weighted face normals", DominantAxis(normal_sum);
  // A closed room (floor and ceiling cancel): the axis most face area is perpendicular to (floor,
  // ceiling and table tops against walls split over two axes), up from the surface centroid
  // towards the middle of the bounds (furniture sits in the lower half).
  Eigen::Vector3d aligned = Eigen::Vector3d::Zero(), centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>(), b = mesh.vertices[f[1]].cast<double>(),
                          c = mesh.vertices[f[2]].cast<double>();
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double w = n.norm();
    if (w <= 0) continue;
    int k = 0;
    if (n.cwiseAbs().maxCoeff(&k) > 0.985 * w) aligned(k) += w;  // within 10 deg of axis k
    centroid += w * (a + b + c) / 3.0;
    lo = lo.cwiseMin(a.cwiseMin(b).cwiseMin(c));
    hi = hi.cwiseMax(a.cwiseMax(b).cwiseMax(c));
  }
  int k = 0;
  if (area > 0 && aligned.maxCoeff(&k) > 0.2 * area) {
    const double below = 0.5 * (lo(k) + hi(k)) - centroid(k) / area;
    if (below != 0)
      return *why = "the axis most face area is perpendicular to, above the surface centroid",
             Eigen::Vector3d::Unit(k) * (below > 0 ? 1.0 : -1.0);
  }
  return *why = "no floor class or dominant normal: the datasets' camera convention", Eigen::Vector3d(0, -1, 0);
}

// world_from_cam of a camera at `eye` looking at `target`, image y along -up.
semslam::Rigid3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(up).normalized();
  const Eigen::Vector3d y = z.cross(x);  // image y down
  Eigen::Matrix3d world_from_cam_rotation;
  world_from_cam_rotation << x, y, z;
  return semslam::Rigid3d(Eigen::Quaterniond(world_from_cam_rotation), eye);
}

// The horizontal directions that azimuth 90 and 0 deg look along, for an up axis (for -y: x and
// z, the views the docs pictures were made with).
std::pair<Eigen::Vector3d, Eigen::Vector3d> HorizontalAxes(const Eigen::Vector3d& up) {
  int k = 0;
  up.cwiseAbs().maxCoeff(&k);
  if (k == 1) return {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ()};
  if (k == 2) return {Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitY()};
  return {Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()};
}

// Vertex colours by class; the classes present (id -> name, colour), unknown in grey.
std::map<uint16_t, std::pair<std::string, std::array<uint8_t, 3>>> ColorByLabel(const semslam::LabelSet& set,
                                                                                semslam::Mesh* mesh) {
  std::map<uint16_t, std::pair<std::string, std::array<uint8_t, 3>>> present;
  mesh->colors.assign(mesh->vertices.size(), kUnknownGrey);
  for (size_t i = 0; i < mesh->vertices.size() && i < mesh->labels.size(); ++i) {
    const uint16_t id = mesh->labels[i];
    const semslam::LabelInfo* info = set.FindById(id);
    const bool unknown = id == semslam::indoor::kUnknown || info == nullptr;
    const std::array<uint8_t, 3> rgb = unknown ? kUnknownGrey : info->rgb;
    mesh->colors[i] = rgb;
    present.emplace(id, std::make_pair(info ? info->name : "class " + std::to_string(id), rgb));
  }
  return present;
}

// A legend box at the top left: a swatch and the name of every class present.
void DrawLegend(const std::map<uint16_t, std::pair<std::string, std::array<uint8_t, 3>>>& present,
                semslam::ColorImage* image) {
  cv::Mat canvas(image->height(), image->width(), CV_8UC3, image->data());  // RGB order throughout
  const int row = 22, pad = 8;
  int width = 0;
  for (const auto& [id, entry] : present) {
    int base = 0;
    width = std::max(width, cv::getTextSize(entry.first, cv::FONT_HERSHEY_SIMPLEX, 0.5, 1, &base).width);
  }
  const int h = pad * 2 + row * static_cast<int>(present.size());
  cv::rectangle(canvas, cv::Rect(0, 0, width + 3 * pad + 16, h), cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(canvas, cv::Rect(0, 0, width + 3 * pad + 16, h), cv::Scalar(90, 90, 90), 1);
  int y = pad;
  for (const auto& [id, entry] : present) {
    const auto& c = entry.second;
    cv::rectangle(canvas, cv::Rect(pad, y + 3, 16, 16), cv::Scalar(c[0], c[1], c[2]), cv::FILLED);
    cv::putText(canvas, entry.first, cv::Point(2 * pad + 16, y + 16), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    y += row;
  }
}

// A point cloud as square splats of `size` pixels, nearest first (z-buffer), unshaded.
semslam::ColorImage RenderSplats(const semslam::Mesh& cloud, const semslam::Camera& camera,
                                 const semslam::Rigid3d& world_from_cam, int size) {
  semslam::ColorImage image(camera.width, camera.height, 3, 255);
  std::vector<float> zbuf(image.num_pixels(), std::numeric_limits<float>::infinity());
  const semslam::Rigid3d cam_from_world = world_from_cam.Inverse();
  for (size_t i = 0; i < cloud.vertices.size(); ++i) {
    const Eigen::Vector3d p = cam_from_world * cloud.vertices[i].cast<double>();
    if (p.z() <= 1e-3) continue;
    const int u = static_cast<int>(std::lround(camera.fx * p.x() / p.z() + camera.cx));
    const int v = static_cast<int>(std::lround(camera.fy * p.y() / p.z() + camera.cy));
    const std::array<uint8_t, 3> rgb = i < cloud.colors.size() ? cloud.colors[i] : kUnknownGrey;
    for (int y = v - size / 2; y < v - size / 2 + size; ++y) {
      for (int x = u - size / 2; x < u - size / 2 + size; ++x) {
        if (!image.Contains(x, y)) continue;
        float& z = zbuf[static_cast<size_t>(y) * image.width() + x];
        if (p.z() >= z) continue;
        z = static_cast<float>(p.z());
        for (int c = 0; c < 3; ++c) image.at(x, y, c) = rgb[c];
      }
    }
  }
  return image;
}

int Fail(const std::string& message) {
  std::fprintf(stderr, "render_mesh_png: error: %s\n", message.c_str());
  return 2;
}

// Every vertex of a point cloud as an axis-aligned cube of edge `edge` centred on it (8 corners,
// 12 triangles, the vertex's colour), so occupied octree voxels render as octovis shows them.
semslam::Mesh VoxelCubes(const semslam::Mesh& cloud, double edge) {
  semslam::Mesh cubes;
  const float h = static_cast<float>(0.5 * edge);
  static const int kFaces[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                                    {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  for (size_t i = 0; i < cloud.vertices.size(); ++i) {
    const uint32_t base = static_cast<uint32_t>(cubes.vertices.size());
    const Eigen::Vector3f& c = cloud.vertices[i];
    for (int k = 0; k < 8; ++k) {
      const float dx = (k == 1 || k == 2 || k == 5 || k == 6) ? h : -h;
      const float dy = (k == 2 || k == 3 || k == 6 || k == 7) ? h : -h;
      cubes.vertices.push_back(c + Eigen::Vector3f(dx, dy, k < 4 ? -h : h));
      cubes.colors.push_back(cloud.colors.empty() ? std::array<uint8_t, 3>{200, 200, 200} : cloud.colors[i]);
    }
    for (const auto& f : kFaces)
      cubes.faces.push_back({base + static_cast<uint32_t>(f[0]), base + static_cast<uint32_t>(f[1]),
                             base + static_cast<uint32_t>(f[2])});
  }
  return cubes;
}

// A rod of square cross-section `width` from a to b (8 corners, 12 triangles) in `rgb`, appended.
void AppendRod(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double width, const std::array<uint8_t, 3>& rgb,
               semslam::Mesh* mesh) {
  const Eigen::Vector3d d = (b - a).normalized();
  const Eigen::Vector3d helper = std::abs(d.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d u = d.cross(helper).normalized() * (0.5 * width), v = d.cross(u).normalized() * (0.5 * width);
  const Eigen::Vector3d ends[2] = {a - d * (0.5 * width), b + d * (0.5 * width)};
  const uint32_t base = static_cast<uint32_t>(mesh->vertices.size());
  for (const Eigen::Vector3d& e : ends)
    for (const Eigen::Vector3d c : std::array<Eigen::Vector3d, 4>{e - u - v, e + u - v, e + u + v, e - u + v}) {
      mesh->vertices.push_back(c.cast<float>());
      mesh->colors.push_back(rgb);
    }
  static const int kRodFaces[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                                       {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  for (const auto& f : kRodFaces)
    mesh->faces.push_back({base + static_cast<uint32_t>(f[0]), base + static_cast<uint32_t>(f[1]),
                           base + static_cast<uint32_t>(f[2])});
}

// The 12 edges of every box of the object map as rods, in the class colours of the indoor set.
semslam::Status AppendBoxes(const std::string& path, double width, semslam::Mesh* mesh) {
  auto map = semslam::io::ReadObjectMapJson(path);
  if (!map.ok()) return map.status();
  const semslam::LabelSet set = semslam::IndoorLabelSet();
  static const int kEdges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                                    {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  if (mesh->colors.size() != mesh->vertices.size()) mesh->colors.assign(mesh->vertices.size(), {200, 200, 200});
  for (const auto& o : map->objects) {
    const semslam::LabelInfo* info = set.FindByName(o.class_name);
    const std::array<uint8_t, 3> rgb = info ? info->rgb : std::array<uint8_t, 3>{230, 30, 30};
    const auto corners = o.box.Corners();
    for (const auto& e : kEdges) AppendRod(corners[e[0]], corners[e[1]], width, rgb, mesh);
  }
  std::printf("boxes: %zu from %s\n", map->objects.size(), path.c_str());
  return semslam::Status::Ok();
}

}  // namespace

int main(int argc, char** argv) {
  RenderArgs args;
  std::string error;
  if (!ParseArgs(argc, argv, &args, &error)) {
    std::fprintf(stderr,
                 "usage: render_mesh_png MESH.ply OUT.png [width height] [azimuth_deg elevation_deg] [zoom] "
                 "[--up auto|x|y|z|-x|-y|-z] [--color_by vertex|label] [--label_set labels.csv] [--point_size_px N] "
                 "[--voxel_m EDGE] [--boxes objects.json] [--box_edge_m E]\n");
    return Fail(error);
  }
  const auto& pos = args.positional;
  const int width = pos.size() > 3 ? std::atoi(pos[2].c_str()) : 1280, height = pos.size() > 3 ? std::atoi(pos[3].c_str()) : 960;
  const double az = (pos.size() > 5 ? std::atof(pos[4].c_str()) : 30.0) * M_PI / 180.0;
  const double el = (pos.size() > 5 ? std::atof(pos[5].c_str()) : 35.0) * M_PI / 180.0;
  const double zoom = pos.size() > 6 ? std::atof(pos[6].c_str()) : 1.0;
  if (width < 1 || height < 1 || !(zoom > 0)) return Fail("width and height must be >= 1 and zoom > 0");
  auto mesh = semslam::io::ReadPly(pos[0]);
  if (!mesh.ok()) return Fail(mesh.status().message());
  Eigen::Vector3f lo, hi;
  if (!mesh->Bounds(&lo, &hi)) return Fail(pos[0] + " has no vertices");
  Eigen::Vector3d up;
  std::string why = "--up";
  if (args.up == "auto") up = AutoUp(*mesh, &why);
  else if (!AxisFromName(args.up, &up)) return Fail("--up must be auto, x, y, z, -x, -y or -z, got '" + args.up + "'");
  std::printf("up: %s (%s)\n", AxisName(up).c_str(), why.c_str());
  std::map<uint16_t, std::pair<std::string, std::array<uint8_t, 3>>> legend;
  if (args.color_by == "label") {
    if (mesh->labels.empty()) return Fail(pos[0] + " has no vertex labels (--color_by label)");
    // The label set: --label_set, else the labels.csv beside the PLY (fuse_tsdf and dataset synth
    // write one), else the indoor set.
    std::string csv = args.label_set;
    const std::filesystem::path beside = std::filesystem::path(pos[0]).parent_path() / "labels.csv";
    std::error_code ec;
    if (csv.empty() && std::filesystem::exists(beside, ec)) csv = beside.string();
    auto set = csv.empty() ? semslam::Expected<semslam::LabelSet>(semslam::IndoorLabelSet())
                           : semslam::LabelSet::ReadCsv(csv);
    if (!set.ok()) return Fail(set.status().message());
    legend = ColorByLabel(*set, &*mesh);
    std::printf("legend:");
    for (const auto& [id, entry] : legend) std::printf(" %s", entry.first.c_str());
    std::printf("\n");
  }
  const Eigen::Vector3d center = (0.5 * (lo + hi)).cast<double>();
  const double radius = std::max(1e-6, 0.5 * (hi - lo).cast<double>().norm());
  const auto [side, front] = HorizontalAxes(up);
  const Eigen::Vector3d fwd_h = std::sin(az) * side + std::cos(az) * front;
  const Eigen::Vector3d dir = (std::cos(el) * fwd_h + std::sin(el) * up).normalized();  // centre -> eye
  const double fov = 45.0 * M_PI / 180.0;
  const double dist = radius / std::sin(fov / 2) / zoom;
  const double f = 0.5 * height / std::tan(fov / 2);
  // Principal point at the image centre (pixel centres at integer coordinates).
  const auto camera = semslam::Camera::Pinhole(width, height, f, f, 0.5 * width - 0.5, 0.5 * height - 0.5);
  const semslam::Rigid3d world_from_cam = LookAt(center + dir * dist, center, up);
  semslam::ColorImage image;
  if (mesh->faces.empty() && args.voxel_m > 0) *mesh = VoxelCubes(*mesh, args.voxel_m);
  if (!args.boxes.empty()) {
    if (mesh->faces.empty()) return Fail("--boxes draws over a mesh; " + pos[0] + " has no faces");
    const double width = args.box_edge_m > 0 ? args.box_edge_m : 2.0 * radius / 300.0;
    if (const auto st = AppendBoxes(args.boxes, width, &*mesh); !st.ok()) return Fail(st.message());
  }
  if (mesh->faces.empty()) {
    image = RenderSplats(*mesh, camera, world_from_cam, args.point_size_px);
  } else {
    semslam::synth::MeshRenderOptions options;
    options.near_m = 1e-3;
    image = semslam::synth::RenderMesh(*mesh, camera, world_from_cam, options).color;
  }
  if (!legend.empty()) DrawLegend(legend, &image);
  const auto s = semslam::io::WriteColorImage(pos[1], image);
  if (!s.ok()) return Fail(s.message());
  return 0;
}
