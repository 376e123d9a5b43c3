#include "semslam/synth/renderer.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "semslam/core/check.h"
#include "semslam/synth/texture.h"

namespace semslam::synth {
namespace {

struct ScreenTri {
  double x[3], y[3], iz[3];  // canvas pixel coordinates and 1/z
  double area;               // twice the signed area, > 0
  int xmin, xmax, ymin, ymax;
  uint32_t face;
};

inline double Edge(double ax, double ay, double bx, double by, double px, double py) {
  return (bx - ax) * (py - ay) - (by - ay) * (px - ax);
}
// Tie rule for pixels exactly on an edge: of the two directions of a shared edge exactly one owns it.
inline bool OwnsEdge(double ax, double ay, double bx, double by) {
  const double dy = by - ay, dx = bx - ax;
  return dy > 0 || (dy == 0 && dx < 0);
}

// Triangles of a mesh (world vertices, faces) in canvas pixels, clipped at z = near_m; *vcam gets
// the vertices in the camera frame.
void SetupTriangles(const std::vector<Eigen::Vector3d>& vertices, const std::vector<std::array<uint32_t, 3>>& faces,
                    const Camera& canvas, const Eigen::Matrix3d& R_cw, const Eigen::Vector3d& t_cw, double near_m,
                    std::vector<Eigen::Vector3d>* vcam, std::vector<ScreenTri>* out) {
  out->clear();
  const double fx = canvas.fx, fy = canvas.fy, cx = canvas.cx, cy = canvas.cy;
  const int W = canvas.width, H = canvas.height;
  std::vector<Eigen::Vector3d>& vc = *vcam;
  vc.resize(vertices.size());
  for (size_t i = 0; i < vc.size(); ++i) vc[i] = R_cw * vertices[i] + t_cw;
  Eigen::Vector3d poly[4];
  for (size_t f = 0; f < faces.size(); ++f) {
    const auto& face = faces[f];
    const Eigen::Vector3d* v[3] = {&vc[face[0]], &vc[face[1]], &vc[face[2]]};
    int n = 0;
    const int inside = (v[0]->z() >= near_m) + (v[1]->z() >= near_m) + (v[2]->z() >= near_m);
    if (inside == 0) continue;
    if (inside == 3) {
      poly[0] = *v[0], poly[1] = *v[1], poly[2] = *v[2];
      n = 3;
    } else {
      // Sutherland-Hodgman against z = near.
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d& a = *v[k];
        const Eigen::Vector3d& b = *v[(k + 1) % 3];
        const bool ain = a.z() >= near_m, bin = b.z() >= near_m;
        if (ain) poly[n++] = a;
        if (ain != bin) {
          const double s = (near_m - a.z()) / (b.z() - a.z());
          poly[n] = a + s * (b - a);
          poly[n].z() = near_m;
          ++n;
        }
      }
    }
    double px[4], py[4], piz[4];
    for (int k = 0; k < n; ++k) {
      piz[k] = 1.0 / poly[k].z();
      px[k] = fx * poly[k].x() * piz[k] + cx;
      py[k] = fy * poly[k].y() * piz[k] + cy;
    }
    for (int k = 1; k + 1 < n; ++k) {
      ScreenTri t;
      int idx[3] = {0, k, k + 1};
      double area = Edge(px[0], py[0], px[k], py[k], px[k + 1], py[k + 1]);
      if (area == 0 || !std::isfinite(area)) continue;
      if (area < 0) {
        std::swap(idx[1], idx[2]);
        area = -area;
      }
      double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
      for (int j = 0; j < 3; ++j) {
        t.x[j] = px[idx[j]], t.y[j] = py[idx[j]], t.iz[j] = piz[idx[j]];
        xmin = std::min(xmin, t.x[j]), xmax = std::max(xmax, t.x[j]);
        ymin = std::min(ymin, t.y[j]), ymax = std::max(ymax, t.y[j]);
      }
      if (xmax < 0 || ymax < 0 || xmin > W - 1 || ymin > H - 1) continue;
      t.xmin = static_cast<int>(std::max(0.0, std::ceil(xmin)));
      t.xmax = static_cast<int>(std::min<double>(W - 1, std::floor(xmax)));
      t.ymin = static_cast<int>(std::max(0.0, std::ceil(ymin)));
      t.ymax = static_cast<int>(std::min<double>(H - 1, std::floor(ymax)));
      if (t.xmin > t.xmax || t.ymin > t.ymax) continue;
      t.area = area;
      t.face = static_cast<uint32_t>(f);
      out->push_back(t);
    }
  }
}

void RasterizeBand(const std::vector<ScreenTri>& tris, int W, int y0, int y1, std::vector<double>* zbuf,
                   std::vector<uint32_t>* ids) {
  for (const ScreenTri& t : tris) {
    const int ya = std::max(y0, t.ymin), yb = std::min(y1 - 1, t.ymax);
    if (ya > yb) continue;
    const bool own0 = OwnsEdge(t.x[1], t.y[1], t.x[2], t.y[2]);
    const bool own1 = OwnsEdge(t.x[2], t.y[2], t.x[0], t.y[0]);
    const bool own2 = OwnsEdge(t.x[0], t.y[0], t.x[1], t.y[1]);
    const double inv_area = 1.0 / t.area;
    // Edge k as a function of x on row y: w_k(x) = A_k x + B_k(y).
    const double A[3] = {-(t.y[2] - t.y[1]), -(t.y[0] - t.y[2]), -(t.y[1] - t.y[0])};
    for (int y = ya; y <= yb; ++y) {
      double* zrow = zbuf->data() + static_cast<size_t>(y) * W;
      uint32_t* irow = ids->data() + static_cast<size_t>(y) * W;
      // Analytic span of x where all three edges are >= 0, widened by one pixel against
      // rounding; the exact per-pixel tests below decide.
      const double B[3] = {Edge(t.x[1], t.y[1], t.x[2], t.y[2], 0, y), Edge(t.x[2], t.y[2], t.x[0], t.y[0], 0, y),
                           Edge(t.x[0], t.y[0], t.x[1], t.y[1], 0, y)};
      double lo = t.xmin, hi = t.xmax;
      bool empty = false;
      for (int k = 0; k < 3; ++k) {
        if (A[k] > 0) {
          lo = std::max(lo, -B[k] / A[k]);
        } else if (A[k] < 0) {
          hi = std::min(hi, -B[k] / A[k]);
        } else if (B[k] < 0) {
          empty = true;
        }
      }
      if (empty || lo > hi + 1) continue;
      const int x0 = std::max(t.xmin, static_cast<int>(std::floor(lo)) - 1);
      const int x1 = std::min(t.xmax, static_cast<int>(std::ceil(hi)) + 1);
      for (int x = x0; x <= x1; ++x) {
        const double w0 = Edge(t.x[1], t.y[1], t.x[2], t.y[2], x, y);
        if (w0 < 0 || (w0 == 0 && !own0)) continue;
        const double w1 = Edge(t.x[2], t.y[2], t.x[0], t.y[0], x, y);
        if (w1 < 0 || (w1 == 0 && !own1)) continue;
        const double w2 = Edge(t.x[0], t.y[0], t.x[1], t.y[1], x, y);
        if (w2 < 0 || (w2 == 0 && !own2)) continue;
        const double iz = (w0 * t.iz[0] + w1 * t.iz[1] + w2 * t.iz[2]) * inv_area;
        if (iz > zrow[x] || (iz == zrow[x] && t.face < irow[x])) {
          zrow[x] = iz;
          irow[x] = t.face;
        }
      }
    }
  }
}

// The z-buffer pass shared by Renderer and RenderMesh: per canvas pixel the nearest face (kNoFace
// where none) and its interpolated 1/z, in parallel over bands of rows.
void RasterizeFaces(const std::vector<ScreenTri>& tris, int W, int H, std::vector<double>* zbuf,
                    std::vector<uint32_t>* ids) {
  zbuf->assign(static_cast<size_t>(W) * H, 0.0);
  ids->assign(static_cast<size_t>(W) * H, kNoFace);
  constexpr int kBand = 8;
  const int bands = (H + kBand - 1) / kBand;
  tbb::this_task_arena::isolate([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, bands), [&](const tbb::blocked_range<int>& r) {
      for (int b = r.begin(); b != r.end(); ++b)
        RasterizeBand(tris, W, b * kBand, std::min(H, (b + 1) * kBand), zbuf, ids);
    });
  });
}

template <typename T>
void Reset(Image<T>* img, int W, int H, int C, T fill, bool wanted) {
  if (!wanted) {
    *img = Image<T>();
  } else if (img->width() == W && img->height() == H && img->channels() == C) {
    std::fill(img->buffer().begin(), img->buffer().end(), fill);
  } else {
    *img = Image<T>(W, H, C, fill);
  }
}

void AllocateOutputs(int W, int H, const RenderOptions& options, RenderedFrame* out) {
  Reset<uint8_t>(&out->color, W, H, 3, 0, options.color);
  Reset<float>(&out->depth, W, H, 1, 0.f, true);
  Reset<uint16_t>(&out->labels, W, H, 1, 0, true);
  Reset<uint16_t>(&out->instances, W, H, 1, 0, true);
  Reset<uint32_t>(&out->faces, W, H, 1, kNoFace, true);
  Reset<float>(&out->cos_incidence, W, H, 1, 0.f, options.incidence);
}

// Shades pixel (x, y) hit by face f along the world ray o + t * dir (dir has camera z = 1).
inline void ShadePixel(const Scene& scene, uint32_t f, const Eigen::Vector3d& n, double t, const Eigen::Vector3d& o,
                       const Eigen::Vector3d& dir, int x, int y, const RenderOptions& options, RenderedFrame* out) {
  out->depth.at(x, y) = static_cast<float>(t);
  out->labels.at(x, y) = scene.face_labels[f];
  out->instances.at(x, y) = static_cast<uint16_t>(std::min<uint32_t>(scene.face_instances[f], 65535));
  out->faces.at(x, y) = f;
  const double nd = n.dot(dir);
  if (options.incidence) out->cos_incidence.at(x, y) = static_cast<float>(std::abs(nd) / dir.norm());
  if (options.color) {
    const Eigen::Vector3d p = o + t * dir;
    const Eigen::Vector3d nf = nd < 0 ? n : Eigen::Vector3d(-n);
    const auto rgb = ShadeSurface(scene.materials[scene.face_materials[f]], p, nf, scene.light_dir_world, scene.ambient);
    uint8_t* c = &out->color.at(x, y, 0);
    c[0] = rgb[0], c[1] = rgb[1], c[2] = rgb[2];
  }
}

// Moller-Trumbore in double; t is the ray parameter (z-depth for a ray with camera z = 1).
inline bool RayHitsFace(const Scene& scene, uint32_t f, const Eigen::Vector3d& o, const Eigen::Vector3d& dir, double* t) {
  const auto& tri = scene.faces[f];
  const Eigen::Vector3d& v0 = scene.vertices[tri[0]];
  const Eigen::Vector3d e1 = scene.vertices[tri[1]] - v0, e2 = scene.vertices[tri[2]] - v0;
  const Eigen::Vector3d p = dir.cross(e2);
  const double det = e1.dot(p);
  if (det == 0) return false;
  const double inv = 1.0 / det;
  const Eigen::Vector3d s = o - v0;
  const double u = s.dot(p) * inv;
  if (u < 0 || u > 1) return false;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = dir.dot(q) * inv;
  if (v < 0 || u + v > 1) return false;
  *t = e2.dot(q) * inv;
  return *t > 0;
}

}  // namespace

RenderCamera::RenderCamera(const Camera& camera) : camera_(camera), canvas_(camera) {
  distorted_ = camera.HasDistortion();
  if (!distorted_) return;
  const int W = camera.width, H = camera.height;
  rays_.assign(static_cast<size_t>(W) * H * 2, std::numeric_limits<double>::quiet_NaN());
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      const Eigen::Vector2d xyd((x - camera.cx) / camera.fx, (y - camera.cy) / camera.fy);
      const auto xy = camera.Undistort(xyd);
      if (!xy || !xy->allFinite()) continue;
      // Reject spurious solutions far outside the pinhole field of view (strong distortion).
      if (std::abs(xy->x()) > 10 || std::abs(xy->y()) > 10) continue;
      const size_t i = (static_cast<size_t>(y) * W + x) * 2;
      rays_[i] = xy->x(), rays_[i + 1] = xy->y();
      xmin = std::min(xmin, xy->x()), xmax = std::max(xmax, xy->x());
      ymin = std::min(ymin, xy->y()), ymax = std::max(ymax, xy->y());
    }
  }
  if (xmin > xmax) xmin = xmax = ymin = ymax = 0;
  // Canvas: same focal lengths, covering every undistorted ray, at most 4x the output size.
  canvas_ = Camera::Pinhole(W, H, camera.fx, camera.fy, camera.cx, camera.cy);
  const double cw = std::min((xmax - xmin) * camera.fx + 3, 4.0 * W);
  const double ch = std::min((ymax - ymin) * camera.fy + 3, 4.0 * H);
  canvas_.width = static_cast<int>(std::ceil(cw));
  canvas_.height = static_cast<int>(std::ceil(ch));
  canvas_.cx = -xmin * camera.fx + 1;
  canvas_.cy = -ymin * camera.fy + 1;
}

bool RenderCamera::Ray(int x, int y, double* xn, double* yn) const {
  if (!distorted_) {
    *xn = (x - camera_.cx) / camera_.fx;
    *yn = (y - camera_.cy) / camera_.fy;
    return true;
  }
  const size_t i = (static_cast<size_t>(y) * camera_.width + x) * 2;
  *xn = rays_[i], *yn = rays_[i + 1];
  return std::isfinite(*xn);
}

Renderer::Renderer(const Scene& scene) : scene_(scene) {
  normals_.resize(scene.faces.size());
  offsets_.resize(scene.faces.size());
  for (size_t f = 0; f < scene.faces.size(); ++f) {
    normals_[f] = scene.FaceNormal(f);
    // Plane through the face's centroid (symmetric in its vertices).
    const auto& t = scene.faces[f];
    const Eigen::Vector3d c = (scene.vertices[t[0]] + scene.vertices[t[1]] + scene.vertices[t[2]]) / 3.0;
    offsets_[f] = normals_[f].dot(c);
  }
}

RenderedFrame Renderer::Render(const RenderCamera& rcam, const Rigid3d& world_from_cam,
                               const RenderOptions& options) const {
  RenderedFrame out;
  RenderInto(rcam, world_from_cam, options, &out);
  return out;
}

void Renderer::RenderInto(const RenderCamera& rcam, const Rigid3d& world_from_cam, const RenderOptions& options,
                          RenderedFrame* out_frame) const {
  const Camera& canvas = rcam.canvas();
  const int CW = canvas.width, CH = canvas.height;
  const Eigen::Matrix3d R_wc = world_from_cam.rotation.toRotationMatrix();
  const Eigen::Vector3d o = world_from_cam.translation;
  const Eigen::Matrix3d R_cw = R_wc.transpose();
  const Eigen::Vector3d t_cw = -R_cw * o;

  // Per-thread scratch reused across frames (fresh large buffers cost a page fault per 4 KiB).
  // The lambdas below run on other threads, so they use these references (never the names of
  // the thread_local variables), and the parallel loops are isolated so that this thread cannot
  // start another RenderInto (e.g. an outer per-frame task) while its scratch is in use.
  thread_local std::vector<ScreenTri> tls_tris;
  thread_local std::vector<double> tls_zbuf;
  thread_local std::vector<uint32_t> tls_ids;
  thread_local std::vector<Eigen::Vector3d> tls_vcam;
  std::vector<ScreenTri>& tris = tls_tris;
  std::vector<double>& zbuf = tls_zbuf;
  std::vector<uint32_t>& ids = tls_ids;
  SetupTriangles(scene_.vertices, scene_.faces, canvas, R_cw, t_cw, std::max(options.near_m, 1e-6), &tls_vcam, &tris);
  RasterizeFaces(tris, CW, CH, &zbuf, &ids);

  const Camera& cam = rcam.camera();
  const int W = cam.width, H = cam.height;
  RenderedFrame& out = *out_frame;
  AllocateOutputs(W, H, options, &out);
  tbb::this_task_arena::isolate([&] {
  tbb::parallel_for(tbb::blocked_range<int>(0, H, 4), [&](const tbb::blocked_range<int>& r) {
    for (int y = r.begin(); y != r.end(); ++y) {
      for (int x = 0; x < W; ++x) {
        double xn, yn;
        if (!rcam.Ray(x, y, &xn, &yn)) continue;
        const Eigen::Vector3d dir = R_wc * Eigen::Vector3d(xn, yn, 1.0);
        size_t ci;
        uint32_t f;
        double t = 0;
        if (rcam.distorted()) {
          // The ray does not pass through a canvas pixel centre: among the faces seen at the
          // 3x3 canvas pixels around it, take the nearest one the exact ray really hits.
          const double px = canvas.fx * xn + canvas.cx, py = canvas.fy * yn + canvas.cy;
          const long cx = std::lround(px), cy = std::lround(py);
          if (cx < 0 || cy < 0 || cx >= CW || cy >= CH) continue;
          ci = static_cast<size_t>(cy) * CW + cx;
          f = kNoFace;
          double best = std::numeric_limits<double>::infinity();
          for (long dy = -1; dy <= 1; ++dy)
            for (long dx = -1; dx <= 1; ++dx) {
              const long qx = cx + dx, qy = cy + dy;
              if (qx < 0 || qy < 0 || qx >= CW || qy >= CH) continue;
              const uint32_t g = ids[static_cast<size_t>(qy) * CW + qx];
              if (g == kNoFace || g == f) continue;
              double tg;
              if (RayHitsFace(scene_, g, o, dir, &tg) && tg < best) best = tg, f = g;
            }
          if (f != kNoFace) {
            t = best;
          } else {
            f = ids[ci];
            if (f == kNoFace) continue;
            t = (offsets_[f] - normals_[f].dot(o)) / normals_[f].dot(dir);
          }
        } else {
          ci = static_cast<size_t>(y) * CW + x;
          f = ids[ci];
          if (f == kNoFace) continue;
          t = (offsets_[f] - normals_[f].dot(o)) / normals_[f].dot(dir);
        }
        const Eigen::Vector3d& n = normals_[f];
        if (!(t > 0) || !std::isfinite(t)) t = 1.0 / zbuf[ci];
        ShadePixel(scene_, f, n, t, o, dir, x, y, options, &out);
      }
    }
  });
  });
}

RenderedFrame RenderReference(const Scene& scene, const Camera& camera, const Rigid3d& world_from_cam,
                              const RenderOptions& options) {
  RenderedFrame out;
  AllocateOutputs(camera.width, camera.height, options, &out);
  const Eigen::Matrix3d R_wc = world_from_cam.rotation.toRotationMatrix();
  const Eigen::Vector3d o = world_from_cam.translation;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const auto ray = camera.Unproject(Eigen::Vector2d(x, y));
      if (!ray) continue;
      const Eigen::Vector3d dir = R_wc * *ray;  // camera z component 1
      double best = std::numeric_limits<double>::infinity();
      uint32_t best_f = kNoFace;
      for (size_t f = 0; f < scene.faces.size(); ++f) {
        double t;
        if (!RayHitsFace(scene, static_cast<uint32_t>(f), o, dir, &t)) continue;
        if (t * ray->z() < options.near_m) continue;
        if (t < best) best = t, best_f = static_cast<uint32_t>(f);
      }
      if (best_f == kNoFace) continue;
      ShadePixel(scene, best_f, scene.FaceNormal(best_f), best, o, dir, x, y, options, &out);
    }
  }
  return out;
}

MeshRender RenderMesh(const Mesh& mesh, const Camera& camera, const Rigid3d& world_from_cam,
                      const MeshRenderOptions& options) {
  SEMSLAM_CHECK_MSG(!camera.HasDistortion(), "RenderMesh renders pinhole cameras");
  SEMSLAM_CHECK(mesh.colors.empty() || mesh.colors.size() == mesh.vertices.size());
  const int W = camera.width, H = camera.height;
  const Eigen::Matrix3d R_cw = world_from_cam.rotation.toRotationMatrix().transpose();
  const Eigen::Vector3d t_cw = -R_cw * world_from_cam.translation;
  std::vector<Eigen::Vector3d> vertices(mesh.vertices.size());
  for (size_t i = 0; i < vertices.size(); ++i) vertices[i] = mesh.vertices[i].cast<double>();
  std::vector<Eigen::Vector3d> vcam;
  std::vector<ScreenTri> tris;
  SetupTriangles(vertices, mesh.faces, camera, R_cw, t_cw, std::max(options.near_m, 1e-6), &vcam, &tris);
  std::vector<double> zbuf;
  std::vector<uint32_t> ids;
  RasterizeFaces(tris, W, H, &zbuf, &ids);

  // Head-light shade per face: the |cosine| between its normal and the ray to its centroid.
  std::vector<double> shade(mesh.faces.size(), options.ambient);
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const auto& t = mesh.faces[f];
    const Eigen::Vector3d &a = vcam[t[0]], &b = vcam[t[1]], &c = vcam[t[2]];
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-15) continue;
    shade[f] = options.ambient + (1 - options.ambient) * std::abs(n.normalized().dot((a + b + c).normalized()));
  }
  MeshRender out;
  out.color = ColorImage(W, H, 3, 0);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int k = 0; k < 3; ++k) out.color.at(x, y, k) = options.background[k];
  out.depth = DepthImage(W, H, 1, 0.f);
  tbb::this_task_arena::isolate([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, H, 4), [&](const tbb::blocked_range<int>& r) {
      for (int y = r.begin(); y != r.end(); ++y)
        for (int x = 0; x < W; ++x) {
          const size_t i = static_cast<size_t>(y) * W + x;
          const uint32_t f = ids[i];
          if (f == kNoFace) continue;
          out.depth.at(x, y) = static_cast<float>(1.0 / zbuf[i]);
          const auto& t = mesh.faces[f];
          // Perspective-correct barycentric weights of the pixel's ray: the weight of vertex k is
          // proportional to the volume spanned by the ray and the opposite edge (camera frame).
          const Eigen::Vector3d ray((x - camera.cx) / camera.fx, (y - camera.cy) / camera.fy, 1.0);
          double w[3];
          double sum = 0;
          for (int k = 0; k < 3; ++k) {
            w[k] = ray.dot(vcam[t[(k + 1) % 3]].cross(vcam[t[(k + 2) % 3]]));
            sum += w[k];
          }
          for (int k = 0; k < 3; ++k) {
            double col = options.default_color[k];
            if (mesh.has_colors()) {
              // Relative to the first vertex, so that a face of one colour gets exactly that colour.
              const double c0 = mesh.colors[t[0]][k];
              col = c0;
              if (sum != 0) col += (w[1] * (mesh.colors[t[1]][k] - c0) + w[2] * (mesh.colors[t[2]][k] - c0)) / sum;
            }
            out.color.at(x, y, k) = static_cast<uint8_t>(std::clamp(col * shade[f], 0.0, 255.0));
          }
        }
    });
  });
  return out;
}

}  // namespace semslam::synth
