#include "semslam/mvs/colmap_workspace.h"

#include <algorithm>
#include <cmath>
#include <fstream>

#include <fmt/format.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "semslam/core/file_util.h"
#include "semslam/io/colmap_model.h"
#include "semslam/io/image_io.h"

namespace semslam::mvs {
namespace {

namespace fs = std::filesystem;

fs::path WorkspaceModelDir(const fs::path& dir) {
  std::error_code ec;
  for (const fs::path& d : {dir / "sparse", dir / "sparse" / "0", dir})
    for (const char* ext : {".bin", ".txt"})
      if (fs::exists(d / (std::string("images") + ext), ec)) return d;
  return {};
}

bool WorkspaceSameCamera(const Camera& a, const Camera& b) {
  return a.width == b.width && a.height == b.height && std::abs(a.fx - b.fx) <= 1e-9 * a.fx &&
         std::abs(a.fy - b.fy) <= 1e-9 * a.fy && std::abs(a.cx - b.cx) <= 1e-9 * a.fx &&
         std::abs(a.cy - b.cy) <= 1e-9 * a.fy;
}

Status WorkspaceWriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) return Status(StatusCode::kIoError, fmt::format("cannot write {}", path.string()));
  return Status::Ok();
}

// A distorted camera's pinhole intrinsics and OpenCV coefficients; false for a model not handled.
bool WorkspaceDistortedCamera(const io::ColmapCamera& c, Camera* pinhole, ColmapUndistortion* u) {
  const std::vector<double>& p = c.params;
  const auto w = static_cast<int>(c.width), h = static_cast<int>(c.height);
  if (c.model == "SIMPLE_RADIAL" && p.size() == 4) {
    *pinhole = Camera::Pinhole(w, h, p[0], p[0], p[1] - 0.5, p[2] - 0.5);
    u->coefficients = {p[3], 0, 0, 0};
  } else if (c.model == "RADIAL" && p.size() == 5) {
    *pinhole = Camera::Pinhole(w, h, p[0], p[0], p[1] - 0.5, p[2] - 0.5);
    u->coefficients = {p[3], p[4], 0, 0};
  } else if ((c.model == "OPENCV" && p.size() == 8) || (c.model == "FULL_OPENCV" && p.size() == 12)) {
    *pinhole = Camera::Pinhole(w, h, p[0], p[1], p[2] - 0.5, p[3] - 0.5);
    u->coefficients.assign(p.begin() + 4, p.end());  // k1 k2 p1 p2 [k3 k4 k5 k6]: OpenCV's order
  } else {
    return false;
  }
  u->model = c.model;
  return true;
}

// The pinhole -> distorted pixel maps of cv::initUndistortRectifyMap (R = I, the same K).
void WorkspaceUndistortMaps(const Camera& cam, ColmapUndistortion* u) {
  const cv::Matx33d k(cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
  const cv::Mat d(1, static_cast<int>(u->coefficients.size()), CV_64F, u->coefficients.data());
  cv::Mat mx, my;
  cv::initUndistortRectifyMap(k, d, cv::Mat(), k, cv::Size(cam.width, cam.height), CV_32FC1, mx, my);
  u->map_x = Image<float>(cam.width, cam.height, 1);
  u->map_y = Image<float>(cam.width, cam.height, 1);
  for (int r = 0; r < cam.height; ++r) {
    std::copy(mx.ptr<float>(r), mx.ptr<float>(r) + cam.width, u->map_x.data() + static_cast<size_t>(r) * cam.width);
    std::copy(my.ptr<float>(r), my.ptr<float>(r) + cam.width, u->map_y.data() + static_cast<size_t>(r) * cam.width);
  }
}

// images/<name>: a link to the source image (a copy where links fail), or the colour written as PNG.
Status WorkspacePlaceImage(const fs::path& out, const ColmapDenseView& v) {
  const fs::path target = out / "images" / v.image_name;
  std::error_code ec;
  fs::create_directories(target.parent_path(), ec);
  fs::remove(target, ec);
  if (v.source_image.empty()) return io::WriteColorImage(target, v.color);
  ec.clear();
  fs::create_symlink(fs::absolute(v.source_image), target, ec);
  if (!ec) return Status::Ok();
  fs::copy_file(v.source_image, target, fs::copy_options::overwrite_existing, ec);
  if (ec)
    return Status(StatusCode::kIoError, fmt::format("cannot link or copy {} to {}: {}", v.source_image.string(),
                                                    target.string(), ec.message()));
  return Status::Ok();
}

// The sparse model of the dense workspace: one PINHOLE camera, the views, sampled cloud points with tracks.
io::ColmapModel WorkspaceSparseModel(const std::vector<ColmapDenseView>& views, const PointCloud& cloud,
                                     size_t max_points) {
  io::ColmapModel model;
  // COLMAP's dense stage (patch_match_stereo, stereo_fusion) back-projects depth-map pixel (col, row)
  // through K with the pixel centre at (col, row), not (col + 0.5, row + 0.5) as its sparse stage
  // does: the principal point is written as is, so stereo_fusion's rays are exactly ours.
  model.cameras[1] = io::ColmapCameraFromPinhole(views.front().camera, 1);
  model.cameras[1].params[2] = views.front().camera.cx;
  model.cameras[1].params[3] = views.front().camera.cy;
  std::vector<Rigid3d> cam_from_world;
  for (size_t k = 0; k < views.size(); ++k) {
    io::ColmapImage im;
    im.image_id = static_cast<uint32_t>(k + 1);
    im.camera_id = 1;
    im.name = views[k].image_name;
    im.cam_from_world = views[k].world_from_cam.Inverse();
    cam_from_world.push_back(im.cam_from_world);
    model.images[im.image_id] = im;
  }
  const size_t step = max_points == 0 ? 0 : std::max<size_t>(1, (cloud.num_vertices() + max_points - 1) / max_points);
  for (size_t i = 0; step > 0 && i < cloud.num_vertices(); i += step) {
    io::ColmapPoint3D pt;
    pt.point3d_id = i + 1;
    pt.xyz = cloud.vertices[i].cast<double>();
    if (cloud.has_colors()) pt.rgb = cloud.colors[i];
    for (size_t k = 0; k < views.size(); ++k) {
      const Eigen::Vector3d pc = cam_from_world[k] * pt.xyz;
      const auto uv = views[k].camera.Project(pc);
      if (!uv) continue;
      const int u = static_cast<int>(std::lround(uv->x())), r = static_cast<int>(std::lround(uv->y()));
      const DepthImage& g = views[k].geometric;
      if (u < 0 || r < 0 || u >= g.width() || r >= g.height()) continue;
      const float d = g.row(r)[u];
      if (!(d > 0) || std::abs(pc.z() - d) > 0.01 * d) continue;
      io::ColmapImage& im = model.images[static_cast<uint32_t>(k + 1)];
      pt.track.push_back({im.image_id, static_cast<uint32_t>(im.points2d.size())});
      im.points2d.push_back(*uv);  // in the convention of the camera above
      im.point3d_ids.push_back(static_cast<int64_t>(pt.point3d_id));
    }
    if (pt.track.size() >= 2) {
      model.points3d[pt.point3d_id] = std::move(pt);
    } else {
      for (const auto& e : pt.track) {  // not a point: leave its observations unassigned
        model.images[e.image_id].point3d_ids[e.point2d_idx] = -1;
      }
    }
  }
  return model;
}

}  // namespace

std::string ColmapFrameName(const std::string& image_name) {
  std::string n = fs::path(image_name).replace_extension().generic_string();
  std::replace(n.begin(), n.end(), '/', '_');
  std::replace(n.begin(), n.end(), '\\', '_');
  return n;
}

Expected<ColmapWorkspace> ReadColmapWorkspace(const fs::path& dir) {
  ColmapWorkspace ws;
  ws.dir = dir;
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    return NotFound(fmt::format("{}: the COLMAP workspace folder does not exist", dir.string()));
  ws.model_dir = WorkspaceModelDir(dir);
  if (ws.model_dir.empty())
    return NotFound(fmt::format("{}: no COLMAP model (expected sparse/, sparse/0/ or the folder itself to hold "
                                "cameras, images and points3D as .bin or .txt)", dir.string()));
  if (!fs::is_directory(dir / "images", ec))
    return NotFound(fmt::format("{}: the workspace has no images/ folder", (dir / "images").string()));
  SEMSLAM_ASSIGN_OR_RETURN(const io::ColmapModel model, io::ReadColmapModel(ws.model_dir));
  if (model.images.empty()) return InvalidArgument(fmt::format("{}: the model has no images", ws.model_dir.string()));
  // The file ReadColmapModel read the cameras from (binary when all three .bin files are there).
  const bool bin = fs::exists(ws.model_dir / "cameras.bin", ec) && fs::exists(ws.model_dir / "images.bin", ec) &&
                   fs::exists(ws.model_dir / "points3D.bin", ec);
  const std::string cameras_file = (ws.model_dir / (bin ? "cameras.bin" : "cameras.txt")).string();
  bool first = true;
  for (const auto& [id, c] : model.cameras) {
    Camera cam;
    ColmapUndistortion u;
    if (!WorkspaceDistortedCamera(c, &cam, &u)) {
      SEMSLAM_ASSIGN_OR_RETURN(cam, io::PinholeFromColmapCamera(c, cameras_file));
    } else if (Status s = cam.Check(); !s.ok()) {
      return InvalidArgument(fmt::format("{}: camera {} ({}): {}", cameras_file, c.camera_id, c.model, s.message()));
    }
    if (!first && (!WorkspaceSameCamera(cam, ws.camera) || u.model != ws.undistortion.model ||
                   u.coefficients != ws.undistortion.coefficients))
      return InvalidArgument(
          fmt::format("{}: camera {} differs from camera {}; mvs_depth needs every image to share "
                      "one camera",
                      cameras_file, c.camera_id, model.cameras.begin()->first));
    if (first && !u.model.empty()) {
      WorkspaceUndistortMaps(cam, &u);
      ws.undistortion = std::move(u);
    }
    if (!first && !WorkspaceSameCamera(cam, ws.camera))
      return InvalidArgument(fmt::format("{}: camera {} differs from camera {}; mvs_depth needs every image to share "
                                         "one camera", cameras_file, c.camera_id,
                                         model.cameras.begin()->first));
    ws.camera = cam;
    first = false;
  }
  for (const auto& [id, im] : model.images)
    ws.images.push_back({im.name, dir / "images" / im.name, im.cam_from_world.Inverse()});
  std::sort(ws.images.begin(), ws.images.end(),
            [](const ColmapWorkspaceImage& a, const ColmapWorkspaceImage& b) { return NaturalLess(a.name, b.name); });
  for (const auto& [id, p] : model.points3d) ws.points.push_back(p.xyz);
  return ws;
}

Expected<ColorImage> ReadColmapWorkspaceImage(const ColmapWorkspace& ws, const fs::path& path) {
  SEMSLAM_ASSIGN_OR_RETURN(ColorImage c, io::ReadColorImage(path));
  const ColmapUndistortion& u = ws.undistortion;
  if (!u.active()) return c;
  if (c.width() != u.map_x.width() || c.height() != u.map_x.height())
    return InvalidArgument(fmt::format("{}: the image is {}x{}, its camera {}x{}", path.string(), c.width(), c.height(),
                                       u.map_x.width(), u.map_x.height()));
  const int type = CV_8UC(c.channels());
  const cv::Mat src(c.height(), c.width(), type, c.data());
  const cv::Mat mx(u.map_x.height(), u.map_x.width(), CV_32FC1, const_cast<float*>(u.map_x.data()));
  const cv::Mat my(u.map_y.height(), u.map_y.width(), CV_32FC1, const_cast<float*>(u.map_y.data()));
  ColorImage out(c.width(), c.height(), c.channels(), 0);
  cv::Mat dst(out.height(), out.width(), type, out.data());
  cv::remap(src, dst, mx, my, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  return out;
}

Status WriteColmapDenseWorkspace(const fs::path& out, const std::vector<ColmapDenseView>& views,
                                 const PointCloud& cloud, size_t max_points) {
  if (views.empty()) return InvalidArgument(fmt::format("{}: no views for the COLMAP dense workspace", out.string()));
  std::error_code ec;
  for (const char* d : {"images", "sparse", "stereo/depth_maps", "stereo/normal_maps", "stereo/consistency_graphs"})
    fs::create_directories(out / d, ec);
  if (ec) return Status(StatusCode::kIoError, fmt::format("cannot create {}: {}", out.string(), ec.message()));
  std::string fusion_cfg, patch_match_cfg;
  for (const ColmapDenseView& v : views) {
    SEMSLAM_RETURN_IF_ERROR(WorkspacePlaceImage(out, v));
    for (const char* sub : {"stereo/depth_maps", "stereo/normal_maps"}) fs::create_directories(
        (out / sub / v.image_name).parent_path(), ec);
    const fs::path depth = out / "stereo" / "depth_maps" / v.image_name;
    const fs::path normal = out / "stereo" / "normal_maps" / v.image_name;
    SEMSLAM_RETURN_IF_ERROR(io::WriteColmapDenseArray(depth.string() + ".photometric.bin", v.photometric));
    SEMSLAM_RETURN_IF_ERROR(io::WriteColmapDenseArray(depth.string() + ".geometric.bin", v.geometric));
    SEMSLAM_RETURN_IF_ERROR(io::WriteColmapDenseArray(normal.string() + ".photometric.bin", v.normal));
    SEMSLAM_RETURN_IF_ERROR(io::WriteColmapDenseArray(normal.string() + ".geometric.bin", v.normal));
    fusion_cfg += v.image_name + "\n";
    patch_match_cfg += v.image_name + "\n__auto__, 20\n";
  }
  SEMSLAM_RETURN_IF_ERROR(WorkspaceWriteText(out / "stereo" / "fusion.cfg", fusion_cfg));
  SEMSLAM_RETURN_IF_ERROR(WorkspaceWriteText(out / "stereo" / "patch-match.cfg", patch_match_cfg));
  return io::WriteColmapModel(out / "sparse", WorkspaceSparseModel(views, cloud, max_points), /*binary=*/false);
}

}  // namespace semslam::mvs
