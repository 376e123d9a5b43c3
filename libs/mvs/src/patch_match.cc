#include "semslam/mvs/patch_match.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include <Eigen/Core>
#include <Eigen/LU>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

namespace semslam::mvs {
namespace {

constexpr int kPmMaxSamples = 256;  // window samples ((2 r / step + 1)^2) at most
constexpr int kPmLanes = 4;        // the view cost's sums run in this many lanes (SSE2 width)
constexpr int kPmMaxPadded = kPmMaxSamples + kPmLanes;  // samples padded to a multiple of kPmLanes
constexpr int kPmMaxViews = 32;
constexpr float kPmMaxCost = 2.0f;
constexpr int kPmGeomLevel = 9;    // the geometric pass's random streams (pyramid levels are 0, 1, ...)

// splitmix64: a per-(pixel, iteration) stream, so results do not depend on the thread schedule.
struct PmRng {
  uint64_t s;
  uint64_t Next() {
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  float Uniform() { return static_cast<float>(Next() >> 40) * (1.0f / 16777216.0f); }  // [0, 1)
  float Gauss() {
    const float u1 = std::max(1e-7f, Uniform()), u2 = Uniform();
    return std::sqrt(-2.0f * std::log(u1)) * std::cos(6.2831853f * u2);
  }
};

PmRng PmMakeRng(uint64_t seed, int x, int y, int iteration) {
  PmRng r{seed * 0x100000001B3ull ^ (static_cast<uint64_t>(y) << 40) ^ (static_cast<uint64_t>(x) << 16) ^
          static_cast<uint64_t>(iteration + 7)};
  r.Next();
  return r;
}

struct PmSource {
  const Image<float>* image = nullptr;
  Eigen::Matrix3f a;  // K_src R K_ref^-1
  Eigen::Vector3f b;  // K_src t
};

struct PmHyp {
  float depth = 0;
  Eigen::Vector3f normal{0, 0, -1};
};

// A neighbouring keyframe's depth map for the geometric term: reference point X -> its camera
// (a X + b, K applied), its depth there back-projected and brought into the reference (c, t).
struct PmGeomView {
  const DepthImage* depth = nullptr;
  Eigen::Matrix3f a;      // K_n R_nr
  Eigen::Vector3f b;      // K_n t_nr
  Eigen::Matrix3f c;      // K_ref R_rn K_n^-1
  Eigen::Vector3f t;      // K_ref t_rn
};

// The reference window at one pixel: the (2r+1)^2 window sampled every `step` pixels and clipped
// to the image is a rectangular grid of nx * ny samples starting at (x0, y0), stored row-major
// with normalised bilateral weights (sum 1).
struct PmWindow {
  int nx = 0, ny = 0;
  float x0 = 0, y0 = 0, step = 1;
  int padded = 0;  // nx * ny rounded up to a multiple of kPmLanes (the padding: weight 0 at sample 0)
  std::array<float, kPmMaxPadded> weight{}, weighted_value{};  // w_i, w_i * r_i
  std::array<float, kPmMaxPadded> qx{}, qy{};                  // the samples' pixel coordinates
  float mean = 0, var = 0;
};

// One pyramid level's PatchMatch problem.
struct PmState {
  const Image<float>* gray = nullptr;
  const DepthDomain* domain = nullptr;
  const PatchMatchOptions* options = nullptr;
  std::vector<PmSource> sources;
  Image<uint32_t>* views = nullptr;  // per pixel: the views of the current hypothesis' top_k
  Eigen::Matrix3f k_inv;
  int top_k = 1;
  int level = 0;
  float min_cos = 0;                 // cos(max_normal_angle_deg)
  bool refine_only = false;          // finer levels: no hypotheses drawn from the whole domain
  PatchMatchResult* out = nullptr;   // cost: photometric + geometric term (the photometric part in photo)
  Image<float>* photo = nullptr;     // with a geometric term: the photometric cost of each pixel's plane
  std::vector<PmGeomView> geom;      // geometric-consistency pass: the neighbouring depth maps
  float geom_weight = 0, geom_max_error = 0, geom_inv_tol = 0;
};

// The first and last window offsets (-r + k * step) whose pixel x + offset lies in [0, size).
void PmClipOffsets(int x, int size, int radius, int step, int* first, int* last) {
  int a = -radius, b = -radius + (2 * radius / step) * step;
  while (x + a < 0) a += step;
  while (x + b >= size) b -= step;
  *first = a, *last = b;
}

// The reference window at (x, y): samples inside the image with their bilateral weights.
void PmFillWindow(const PmState& st, int x, int y, PmWindow* w) {
  const PatchMatchOptions& o = *st.options;
  const Image<float>& im = *st.gray;
  const int r = o.window_radius, step = o.window_step;
  int ax = 0, bx = 0, ay = 0, by = 0;
  PmClipOffsets(x, im.width(), r, step, &ax, &bx);
  PmClipOffsets(y, im.height(), r, step, &ay, &by);
  w->nx = (bx - ax) / step + 1;
  w->ny = (by - ay) / step + 1;
  w->x0 = static_cast<float>(x + ax);
  w->y0 = static_cast<float>(y + ay);
  w->step = static_cast<float>(step);
  const float centre = im.at(x, y);
  const float inv_s = 1.0f / static_cast<float>(2 * o.sigma_spatial_px * o.sigma_spatial_px);
  const float inv_c = 1.0f / static_cast<float>(2 * o.sigma_color * o.sigma_color);
  float sw = 0, swv = 0, swvv = 0;
  int i = 0;
  for (int dy = ay; dy <= by; dy += step) {
    const float* row = im.row(y + dy) + x;
    for (int dx = ax; dx <= bx; dx += step, ++i) {
      const float v = row[dx];
      const float dc = v - centre;
      const float wt = std::exp(-static_cast<float>(dx * dx + dy * dy) * inv_s - dc * dc * inv_c);
      w->weight[i] = wt;
      w->weighted_value[i] = v;
      sw += wt, swv += wt * v, swvv += wt * v * v;
    }
  }
  const float inv_sw = 1.0f / sw;
  for (int k = 0; k < i; ++k) {
    w->weight[k] *= inv_sw;
    w->weighted_value[k] *= w->weight[k];
    w->qx[k] = w->x0 + static_cast<float>(k % w->nx) * w->step;
    w->qy[k] = w->y0 + static_cast<float>(k / w->nx) * w->step;
  }
  w->padded = (i + kPmLanes - 1) / kPmLanes * kPmLanes;
  for (int k = i; k < w->padded; ++k) w->weight[k] = 0, w->weighted_value[k] = 0, w->qx[k] = w->x0, w->qy[k] = w->y0;
  w->mean = swv * inv_sw;
  w->var = swvv * inv_sw - w->mean * w->mean;
}

Eigen::Vector3f PmRay(const PmState& st, int x, int y) {
  return st.k_inv * Eigen::Vector3f(static_cast<float>(x), static_cast<float>(y), 1.0f);
}

// 1 - weighted NCC of the window warped into one source by the hypothesis' plane. The samples
// form a rectangle over which the homography's denominator is affine: when it is positive at the
// four corners and they map into the image, every sample does (a convex quadrilateral), so the
// inner loop needs no bounds test and steps the homography incrementally along each row.
float PmViewCost(const PmWindow& w, const PmSource& s, const Eigen::Vector3f& m, float plane_c) {
  const Eigen::Matrix3f h = s.a + s.b * (m.transpose() / plane_c);
  const Image<float>& im = *s.image;
  const int wd = im.width(), ht = im.height();
  const float xmax = static_cast<float>(wd - 1), ymax = static_cast<float>(ht - 1);
  const float xs[2] = {w.x0, w.x0 + static_cast<float>(w.nx - 1) * w.step};
  const float ys[2] = {w.y0, w.y0 + static_cast<float>(w.ny - 1) * w.step};
  for (const float qy : ys) {
    for (const float qx : xs) {
      const float hz = h(2, 0) * qx + h(2, 1) * qy + h(2, 2);
      if (!(hz > 1e-6f)) return kPmMaxCost;
      const float u = (h(0, 0) * qx + h(0, 1) * qy + h(0, 2)) / hz;
      const float v = (h(1, 0) * qx + h(1, 1) * qy + h(1, 2)) / hz;
      if (!(u >= 0.0f && v >= 0.0f && u <= xmax && v <= ymax)) return kPmMaxCost;
    }
  }
  // Three passes the compiler vectorises except the second (gathers): the samples' source
  // coordinates and bilinear cells, the gathers, the interpolation and the weighted sums in lanes.
  const int n = w.padded;
  const float h00 = h(0, 0), h01 = h(0, 1), h02 = h(0, 2), h10 = h(1, 0), h11 = h(1, 1), h12 = h(1, 2);
  const float h20 = h(2, 0), h21 = h(2, 1), h22 = h(2, 2);
  const float cell_xmax = xmax - 1.0f, cell_ymax = ymax - 1.0f;
  alignas(16) float fx[kPmMaxPadded], fy[kPmMaxPadded];
  alignas(16) int cx[kPmMaxPadded], cy[kPmMaxPadded];
  for (int i = 0; i < n; ++i) {
    const float qx = w.qx[i], qy = w.qy[i];
    const float inv = 1.0f / (h20 * qx + h21 * qy + h22);
    const float u = (h00 * qx + h01 * qy + h02) * inv, v = (h10 * qx + h11 * qy + h12) * inv;
    const float x0 = std::min(static_cast<float>(static_cast<int>(u)), cell_xmax);
    const float y0 = std::min(static_cast<float>(static_cast<int>(v)), cell_ymax);
    fx[i] = u - x0, fy[i] = v - y0;
    cx[i] = static_cast<int>(x0), cy[i] = static_cast<int>(y0);
  }
  const float* data = im.data();
  alignas(16) float p00[kPmMaxPadded], p01[kPmMaxPadded], p10[kPmMaxPadded], p11[kPmMaxPadded];
  for (int i = 0; i < n; ++i) {
    const float* r0 = data + static_cast<size_t>(cy[i]) * static_cast<size_t>(wd) + cx[i];
    p00[i] = r0[0], p01[i] = r0[1], p10[i] = r0[wd], p11[i] = r0[wd + 1];
  }
  float a1[kPmLanes] = {}, a2[kPmLanes] = {}, a3[kPmLanes] = {};
  for (int i = 0; i < n; i += kPmLanes) {
    for (int l = 0; l < kPmLanes; ++l) {
      const int k = i + l;
      const float top = p00[k] + fx[k] * (p01[k] - p00[k]), bottom = p10[k] + fx[k] * (p11[k] - p10[k]);
      const float sv = top + fy[k] * (bottom - top);
      a1[l] += w.weight[k] * sv;
      a2[l] += w.weight[k] * sv * sv;
      a3[l] += w.weighted_value[k] * sv;
    }
  }
  const float s1 = (a1[0] + a1[1]) + (a1[2] + a1[3]);
  const float s2 = (a2[0] + a2[1]) + (a2[2] + a2[3]);
  const float s3 = (a3[0] + a3[1]) + (a3[2] + a3[3]);
  const float vs = s2 - s1 * s1;
  const float cov = s3 - s1 * w.mean;
  if (vs < 1e-6f || w.var < 1e-6f) return kPmMaxCost;
  return std::clamp(1.0f - cov / std::sqrt(vs * w.var), 0.0f, kPmMaxCost);
}

// The view costs of one hypothesis: the views of `mask` into costs[j] (1 - NCC), or, with a bound,
// until their mean can no longer be below it (the first view costs on their own already reach it:
// the costs are >= 0); returns their mean (>= bound when cut short).
float PmMaskedCost(const PmWindow& w, const PmState& st, const Eigen::Vector3f& m, float plane_c, uint32_t mask,
                   float bound, float* costs) {
  const int n = static_cast<int>(st.sources.size());
  int count = 0;
  for (int j = 0; j < n; ++j) count += (mask >> j) & 1u;
  const float inv_count = 1.0f / static_cast<float>(count);
  float sum = 0;
  for (int j = 0; j < n; ++j) {
    if (!(mask & (1u << j))) continue;
    costs[j] = PmViewCost(w, st.sources[j], m, plane_c);
    sum += costs[j];
    if (!(sum * inv_count < bound)) return sum * inv_count;
  }
  return sum * inv_count;
}

// Multi-view cost: the mean of the top_k lowest view costs, over the views the warped window falls
// inside when fewer than top_k do (a pixel near the border seen by one source is matched in that
// one: two-view stereo, left to the cost limit and the geometric consistency). With a view mask (per-pixel view
// selection) only the masked views are evaluated and averaged (stopping once the mean cannot get
// below `bound`; their costs go to view_costs); without one (mask 0) every view is evaluated, except
// those of known_mask whose costs view_costs already holds, and *selected receives the mask of the
// top_k views.
float PmCost(const PmState& st, const PmWindow& w, const Eigen::Vector3f& ray, const PmHyp& h, uint32_t mask,
             uint32_t* selected, float bound = kPmMaxCost + 1.0f, float* view_costs = nullptr,
             uint32_t known_mask = 0) {
  const float plane_c = h.normal.dot(ray * h.depth);
  if (!(plane_c < 0.0f)) return kPmMaxCost;
  const Eigen::Vector3f m = st.k_inv.transpose() * h.normal;
  const int n = static_cast<int>(st.sources.size());
  std::array<float, kPmMaxViews> local{};
  float* vc = view_costs ? view_costs : local.data();
  if (mask != 0) return PmMaskedCost(w, st, m, plane_c, mask, bound, vc);
  std::array<std::pair<float, int>, kPmMaxViews> costs{};
  int seen = 0;  // views the warped window falls inside
  for (int j = 0; j < n; ++j) {
    costs[j] = {(known_mask & (1u << j)) ? vc[j] : PmViewCost(w, st.sources[j], m, plane_c), j};
    seen += costs[j].first < kPmMaxCost ? 1 : 0;
  }
  const int k = std::max(1, std::min(st.top_k, seen));
  std::partial_sort(costs.begin(), costs.begin() + k, costs.begin() + n);
  float sum = 0;
  uint32_t sel = 0;
  for (int j = 0; j < k; ++j) sum += costs[j].first, sel |= 1u << costs[j].second;
  if (selected) *selected = sel;
  return sum / static_cast<float>(k);
}

// The neighbouring map's depth at a sub-pixel position: bilinear where its 4 pixels hold one
// surface (within 1 % of each other), else the nearest pixel's (as the consistency filter reads it).
float PmGeomDepthAt(const DepthImage& d, float u, float v) {
  const int x0 = std::min(static_cast<int>(u), d.width() - 2), y0 = std::min(static_cast<int>(v), d.height() - 2);
  const float a = d.at(x0, y0), b = d.at(x0 + 1, y0), c = d.at(x0, y0 + 1), e = d.at(x0 + 1, y0 + 1);
  const float lo = std::min(std::min(a, b), std::min(c, e)), hi = std::max(std::max(a, b), std::max(c, e));
  const float fx = u - static_cast<float>(x0), fy = v - static_cast<float>(y0);
  if (lo > 0 && hi - lo <= 0.01f * lo) return (1 - fy) * ((1 - fx) * a + fx * b) + fy * ((1 - fx) * c + fx * e);
  return d.at(x0 + (fx >= 0.5f ? 1 : 0), y0 + (fy >= 0.5f ? 1 : 0));
}

// The geometric term of a hypothesis (COLMAP's geom_consistency, forward-backward): the point at
// `depth` on the ray of (x, y) projected into each neighbouring depth map that sees it, that map's
// depth there back-projected and projected into the reference; the error is the larger of the
// reprojection distance (px) and the relative depth difference / geom_depth_tolerance, capped at
// geom_max_error (also where the neighbour has no depth); geom_weight times the mean over the
// neighbours that see the point (0 where none does).
float PmGeomTerm(const PmState& st, const Eigen::Vector3f& ray, float depth, int x, int y) {
  if (st.geom.empty()) return 0.0f;
  const Eigen::Vector3f p_ref = ray * depth;
  float sum = 0;
  int n = 0;
  for (const PmGeomView& g : st.geom) {
    const Eigen::Vector3f p = g.a * p_ref + g.b;
    if (!(p.z() > 1e-6f)) continue;
    const float u = p.x() / p.z(), v = p.y() / p.z();
    const DepthImage& dm = *g.depth;
    if (!(u >= 0.0f && v >= 0.0f && u <= static_cast<float>(dm.width() - 1) &&
          v <= static_cast<float>(dm.height() - 1)))
      continue;
    ++n;
    const float dn = PmGeomDepthAt(dm, u, v);
    float e = st.geom_max_error;
    if (dn > 0) {
      const Eigen::Vector3f q = g.c * Eigen::Vector3f(dn * u, dn * v, dn) + g.t;
      if (q.z() > 1e-6f) {
        const float du = q.x() / q.z() - static_cast<float>(x), dv = q.y() / q.z() - static_cast<float>(y);
        const float rel = std::abs(q.z() - depth) / depth * st.geom_inv_tol;
        e = std::min(std::max(std::sqrt(du * du + dv * dv), rel), st.geom_max_error);
      }
    }
    sum += e;
  }
  return n ? st.geom_weight * sum / static_cast<float>(n) : 0.0f;
}

bool PmNormalOk(const Eigen::Vector3f& n, const Eigen::Vector3f& ray_unit, float min_cos) {
  return -n.dot(ray_unit) >= min_cos;
}

Eigen::Vector3f PmRandomNormal(PmRng& rng, const Eigen::Vector3f& ray_unit, float min_cos) {
  for (int tries = 0; tries < 16; ++tries) {
    Eigen::Vector3f n(rng.Gauss(), rng.Gauss(), rng.Gauss());
    if (n.norm() < 1e-6f) continue;
    n.normalize();
    if (n.dot(ray_unit) > 0) n = -n;
    if (PmNormalOk(n, ray_unit, min_cos)) return n;
  }
  return -ray_unit;
}

float PmRandomDepth(PmRng& rng, float dmin, float dmax) {
  const float a = 1.0f / dmax, b = 1.0f / dmin;  // uniform in inverse depth
  return 1.0f / (a + (b - a) * rng.Uniform());
}

PmHyp PmGetHyp(const PatchMatchResult& r, int x, int y) {
  return {r.depth.at(x, y), Eigen::Vector3f(r.normal.at(x, y, 0), r.normal.at(x, y, 1), r.normal.at(x, y, 2))};
}

// Stores a pixel's plane with its cost (photometric + geometric term) and photometric cost.
void PmStore(const PmState& st, int x, int y, const PmHyp& h, float cost, float photometric) {
  PatchMatchResult* r = st.out;
  r->depth.at(x, y) = h.depth;
  for (int c = 0; c < 3; ++c) r->normal.at(x, y, c) = h.normal(c);
  r->cost.at(x, y) = cost;
  if (st.photo) st.photo->at(x, y) = photometric;
}

// The random stream of one pixel in one sweep: distinct per level and iteration (-1: initialisation).
PmRng PmPixelRng(const PmState& st, int x, int y, int iteration) {
  return PmMakeRng(st.options->seed, x, y, iteration + 1000 * st.level);
}

void PmInitPixel(const PmState& st, int x, int y, PmWindow* w) {
  const PatchMatchOptions& o = *st.options;
  const float dmin = st.domain->min_depth.at(x, y), dmax = st.domain->max_depth.at(x, y);
  const Eigen::Vector3f ray = PmRay(st, x, y);
  const Eigen::Vector3f ray_unit = ray.normalized();
  PmFillWindow(st, x, y, w);
  PmRng rng = PmPixelRng(st, x, y, -1);
  PmHyp best{PmRandomDepth(rng, dmin, dmax), PmRandomNormal(rng, ray_unit, st.min_cos)};
  uint32_t sel = 0;
  float best_cost = PmCost(st, *w, ray, best, 0, &sel);
  for (int k = 0; k < o.sweep_planes; ++k) {
    const float a = 1.0f / dmax, b = 1.0f / dmin;
    const float t = (static_cast<float>(k) + 0.5f) / static_cast<float>(o.sweep_planes);
    const PmHyp h{1.0f / (a + (b - a) * t), Eigen::Vector3f(0, 0, -1)};
    uint32_t s = 0;
    const float c = PmCost(st, *w, ray, h, 0, &s);
    if (c < best_cost) best = h, best_cost = c, sel = s;
  }
  PmStore(st, x, y, best, best_cost, best_cost);
  st.views->at(x, y) = sel;
}

// A finer level's pixel starts from the plane of its parent pixel one level up (the same plane in
// the camera frame, cut by this pixel's ray), scored on all views.
void PmUpsamplePixel(const PmState& st, const PatchMatchResult& coarse, const Eigen::Matrix3f& coarse_k_inv, int x,
                     int y, PmWindow* w) {
  const int px = std::min(x / 2, coarse.depth.width() - 1), py = std::min(y / 2, coarse.depth.height() - 1);
  PmHyp h = PmGetHyp(coarse, px, py);
  const Eigen::Vector3f ray = PmRay(st, x, y);
  const float c = h.normal.dot(coarse_k_inv * Eigen::Vector3f(static_cast<float>(px), static_cast<float>(py), 1.0f) *
                               h.depth);
  const float den = h.normal.dot(ray);
  if (c < 0.0f && den < 0.0f) h.depth = c / den;
  h.depth = std::clamp(h.depth, st.domain->min_depth.at(x, y), st.domain->max_depth.at(x, y));
  PmFillWindow(st, x, y, w);
  uint32_t sel = 0;
  const float cost = PmCost(st, *w, ray, h, 0, &sel);
  PmStore(st, x, y, h, cost + PmGeomTerm(st, ray, h.depth, x, y), cost);
  st.views->at(x, y) = sel;
}

// The geometric pass's pixel starts from the photometric pass's plane, scored on all views plus
// the geometric term.
void PmGeomInitPixel(const PmState& st, const PatchMatchResult& initial, int x, int y, PmWindow* w) {
  PmHyp h = PmGetHyp(initial, x, y);
  h.depth = std::clamp(h.depth, st.domain->min_depth.at(x, y), st.domain->max_depth.at(x, y));
  const Eigen::Vector3f ray = PmRay(st, x, y);
  PmFillWindow(st, x, y, w);
  uint32_t sel = 0;
  const float cost = PmCost(st, *w, ray, h, 0, &sel);
  PmStore(st, x, y, h, cost + PmGeomTerm(st, ray, h.depth, x, y), cost);
  st.views->at(x, y) = sel;
}

// Candidates of one update: propagation from the other colour, then random and perturbed planes
// whose ranges shrink with `scale_index`.
int PmCandidates(const PmState& st, int x, int y, int iteration, int scale_index, const PmHyp& cur,
                 const Eigen::Vector3f& ray, std::array<PmHyp, 16>* cand) {
  static constexpr int kOff[8][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}, {-5, 0}, {5, 0}, {0, -5}, {0, 5}};
  const PatchMatchResult& r = *st.out;
  const float dmin = st.domain->min_depth.at(x, y), dmax = st.domain->max_depth.at(x, y);
  const Eigen::Vector3f ray_unit = ray.normalized();
  const float min_cos = st.min_cos;
  int n = 0;
  const int n_off = st.refine_only && st.options->fine_near_propagation_only ? 4 : 8;  // kOff: near ones first
  for (int oi = 0; oi < n_off; ++oi) {
    const int qx = x + kOff[oi][0], qy = y + kOff[oi][1];
    if (!r.depth.Contains(qx, qy)) continue;
    const PmHyp q = PmGetHyp(r, qx, qy);
    const float c = q.normal.dot(PmRay(st, qx, qy) * q.depth);
    const float den = q.normal.dot(ray);
    if (!(den < 0.0f) || !PmNormalOk(q.normal, ray_unit, min_cos)) continue;
    const float d = c / den;
    if (d >= dmin && d <= dmax) (*cand)[n++] = {d, q.normal};
  }
  PmRng rng = PmPixelRng(st, x, y, iteration);
  const float scale = std::pow(0.5f, static_cast<float>(scale_index));
  const auto perturb_depth = [&](float s) {
    return std::clamp(cur.depth * (1.0f + s * (2.0f * rng.Uniform() - 1.0f)), dmin, dmax);
  };
  const auto perturb_normal = [&](float s) {
    Eigen::Vector3f p = (cur.normal + s * Eigen::Vector3f(rng.Gauss(), rng.Gauss(), rng.Gauss())).normalized();
    return PmNormalOk(p, ray_unit, min_cos) ? p : cur.normal;
  };
  if (!st.refine_only) {
    const float rand_d = PmRandomDepth(rng, dmin, dmax);
    const Eigen::Vector3f rand_n = PmRandomNormal(rng, ray_unit, min_cos);
    (*cand)[n++] = {rand_d, rand_n};
    (*cand)[n++] = {rand_d, cur.normal};
    (*cand)[n++] = {cur.depth, rand_n};
  }
  (*cand)[n++] = {perturb_depth(0.1f * scale), cur.normal};
  (*cand)[n++] = {cur.depth, perturb_normal(0.3f * scale)};
  (*cand)[n++] = {perturb_depth(0.05f * scale), perturb_normal(0.15f * scale)};
  (*cand)[n++] = {perturb_depth(0.01f * scale), perturb_normal(0.05f * scale)};
  return n;
}

// True when two hypotheses are the same plane up to float rounding (neighbours that took the same
// plane propagate it back: scoring it again cannot win).
bool PmSamePlane(const PmHyp& a, const PmHyp& b) {
  return a.normal == b.normal && std::abs(a.depth - b.depth) <= 1e-6f * a.depth;
}

// Candidates are scored on the pixel's selected views (a candidate's cost there is at least its
// top_k cost over all views); the winner is then re-scored on all views, which also reselects them.
void PmUpdatePixel(const PmState& st, int x, int y, int iteration, int scale_index, PmWindow* w) {
  const Eigen::Vector3f ray = PmRay(st, x, y);
  const PmHyp current = PmGetHyp(*st.out, x, y);
  PmHyp best = current;
  float best_cost = st.out->cost.at(x, y);
  const uint32_t mask = st.views->at(x, y);
  std::array<PmHyp, 16> cand;
  const int n = PmCandidates(st, x, y, iteration, scale_index, best, ray, &cand);
  PmFillWindow(st, x, y, w);
  bool changed = false;
  std::array<float, kPmMaxViews> cand_costs{}, best_costs{};  // the masked views' costs
  for (int i = 0; i < n; ++i) {
    bool seen = PmSamePlane(cand[i], current);
    for (int j = 0; j < i && !seen; ++j) seen = PmSamePlane(cand[i], cand[j]);
    if (seen) continue;
    const float g = PmGeomTerm(st, ray, cand[i].depth, x, y);
    if (!(g < best_cost)) continue;  // the photometric cost is >= 0
    const float c = PmCost(st, *w, ray, cand[i], mask, nullptr, best_cost - g, cand_costs.data()) + g;
    if (c < best_cost) best = cand[i], best_cost = c, changed = true, best_costs = cand_costs;
  }
  if (!changed) return;  // plane, cost and views stay
  uint32_t sel = mask;
  const float photometric = PmCost(st, *w, ray, best, 0, &sel, kPmMaxCost + 1.0f, best_costs.data(), mask);
  PmStore(st, x, y, best, photometric + PmGeomTerm(st, ray, best.depth, x, y), photometric);
  st.views->at(x, y) = sel;
}

// Runs `pixel(x, y, window)` over the rows in parallel: every pixel (colour < 0) or the pixels with
// (x + y) % 2 == colour.
template <typename PixelFn>
void PmForPixels(int width, int height, int colour, const PixelFn& pixel) {
  tbb::parallel_for(tbb::blocked_range<int>(0, height), [&](const tbb::blocked_range<int>& rows) {
    PmWindow w;
    for (int y = rows.begin(); y < rows.end(); ++y) {
      const int first = colour < 0 ? 0 : (y + colour) % 2, step = colour < 0 ? 1 : 2;
      for (int x = first; x < width; x += step) pixel(x, y, &w);
    }
  });
}

// Red-black sweeps of one level; the perturbation ranges shrink from 0.5^first_scale.
void PmIterate(const PmState& st, int iterations, int first_scale) {
  const int w = st.gray->width(), h = st.gray->height();
  for (int it = 0; it < iterations; ++it) {
    for (int colour = 0; colour < 2; ++colour)
      PmForPixels(w, h, colour,
                  [&](int x, int y, PmWindow* win) { PmUpdatePixel(st, x, y, it, first_scale + it, win); });
  }
}

// One pyramid level's inputs: the reference and sources scaled by 0.5^level, the domain likewise.
struct PmLevelInput {
  Image<float> ref_gray;
  Camera ref_camera;
  std::vector<Image<float>> src_gray;
  std::vector<Camera> src_camera;
  DepthDomain domain;
};

// Half-size image by 2x2 box averaging (odd sizes: the last column / row averages what exists).
Image<float> PmHalve(const Image<float>& im, int w, int h) {
  Image<float> out(w, h, 1, 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float sum = 0;
      int n = 0;
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx)
          if (im.Contains(2 * x + dx, 2 * y + dy)) sum += im.at(2 * x + dx, 2 * y + dy), ++n;
      out.at(x, y) = n ? sum / static_cast<float>(n)
                       : im.at(std::min(2 * x, im.width() - 1), std::min(2 * y, im.height() - 1));
    }
  return out;
}

// Half-size domain: each coarse pixel searches the union of its 2x2 block's intervals.
DepthDomain PmHalveDomain(const DepthDomain& d, int w, int h) {
  DepthDomain out{Image<float>(w, h, 1, 0.0f), Image<float>(w, h, 1, 0.0f)};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float lo = std::numeric_limits<float>::max(), hi = 0;
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) {
          const int fx = std::min(2 * x + dx, d.min_depth.width() - 1);
          const int fy = std::min(2 * y + dy, d.min_depth.height() - 1);
          lo = std::min(lo, d.min_depth.at(fx, fy));
          hi = std::max(hi, d.max_depth.at(fx, fy));
        }
      out.min_depth.at(x, y) = lo;
      out.max_depth.at(x, y) = hi;
    }
  return out;
}

// Levels: the full resolution, then halvings while at most pyramid_levels and the coarser
// reference stays at least min_level_width_px wide.
std::vector<PmLevelInput> PmBuildPyramid(const MvsImage& ref, const std::vector<MvsImage>& sources,
                                         const DepthDomain& domain, const PatchMatchOptions& o) {
  std::vector<PmLevelInput> levels(1);
  levels[0].ref_gray = ref.gray;
  levels[0].ref_camera = ref.camera;
  for (const MvsImage& s : sources) {
    levels[0].src_gray.push_back(s.gray);
    levels[0].src_camera.push_back(s.camera);
  }
  levels[0].domain = domain;
  while (static_cast<int>(levels.size()) < o.pyramid_levels) {
    const PmLevelInput& fine = levels.back();
    const Camera rc = fine.ref_camera.Scaled(0.5);
    if (rc.width < o.min_level_width_px || rc.height < 8) break;
    PmLevelInput next;
    next.ref_camera = rc;
    next.ref_gray = PmHalve(fine.ref_gray, rc.width, rc.height);
    bool small = false;
    for (size_t j = 0; j < fine.src_gray.size(); ++j) {
      const Camera sc = fine.src_camera[j].Scaled(0.5);
      small = small || sc.width < 2 || sc.height < 2;
      next.src_gray.push_back(PmHalve(fine.src_gray[j], sc.width, sc.height));
      next.src_camera.push_back(sc);
    }
    if (small) break;
    next.domain = PmHalveDomain(fine.domain, rc.width, rc.height);
    levels.push_back(std::move(next));
  }
  return levels;
}

PmState PmMakeState(const PmLevelInput& in, const Rigid3d& world_from_ref, const std::vector<MvsImage>& sources,
                    const PatchMatchOptions& options, int level) {
  PmState st;
  st.gray = &in.ref_gray;
  st.domain = &in.domain;
  st.options = &options;
  st.level = level;
  st.k_inv = in.ref_camera.K().inverse().cast<float>();
  st.top_k = std::min<int>(options.top_k, static_cast<int>(sources.size()));
  st.min_cos = static_cast<float>(std::cos(options.max_normal_angle_deg * M_PI / 180.0));
  for (size_t j = 0; j < sources.size(); ++j) {
    const Rigid3d src_from_ref = sources[j].world_from_cam.Inverse() * world_from_ref;
    const Eigen::Matrix3d k_src = in.src_camera[j].K();
    PmSource ps;
    ps.image = &in.src_gray[j];
    ps.a = (k_src * src_from_ref.rotation.toRotationMatrix() * in.ref_camera.K().inverse()).cast<float>();
    ps.b = (k_src * src_from_ref.translation).cast<float>();
    st.sources.push_back(ps);
  }
  return st;
}

// The neighbouring depth maps of the geometric pass, in the reference frame of `st`.
void PmAddGeomViews(PmState* st, const Camera& ref_camera, const Rigid3d& world_from_ref,
                    const std::vector<PosedDepth>& neighbours, const PatchMatchOptions& o) {
  const Eigen::Matrix3d k_ref = ref_camera.K();
  for (const PosedDepth& n : neighbours) {
    const Rigid3d n_from_ref = n.world_from_cam.Inverse() * world_from_ref;
    const Rigid3d ref_from_n = n_from_ref.Inverse();
    const Eigen::Matrix3d k_n = n.camera.K();
    PmGeomView g;
    g.depth = &n.depth;
    g.a = (k_n * n_from_ref.rotation.toRotationMatrix()).cast<float>();
    g.b = (k_n * n_from_ref.translation).cast<float>();
    g.c = (k_ref * ref_from_n.rotation.toRotationMatrix() * k_n.inverse()).cast<float>();
    g.t = (k_ref * ref_from_n.translation).cast<float>();
    st->geom.push_back(g);
  }
  st->geom_weight = static_cast<float>(o.geom_weight);
  st->geom_max_error = static_cast<float>(o.geom_max_error);
  st->geom_inv_tol = static_cast<float>(1.0 / o.geom_depth_tolerance);
}

Status PmCheckInputs(const MvsImage& ref, const std::vector<MvsImage>& sources, const DepthDomain& domain) {
  const auto check_image = [](const MvsImage& im, const std::string& what) -> Status {
    if (Status s = im.camera.Check(); !s.ok()) return s;
    if (im.camera.HasDistortion()) return InvalidArgument(what + ": PatchMatch needs undistorted (pinhole) images");
    if (im.gray.width() != im.camera.width || im.gray.height() != im.camera.height || im.gray.channels() != 1)
      return InvalidArgument(what + ": a 1-channel image of the camera's size was expected");
    if (im.gray.width() < 2 || im.gray.height() < 2) return InvalidArgument(what + ": image smaller than 2x2");
    return Status::Ok();
  };
  if (sources.empty()) return InvalidArgument("PatchMatch: no source view");
  if (sources.size() > static_cast<size_t>(kPmMaxViews))
    return InvalidArgument("PatchMatch: at most " + std::to_string(kPmMaxViews) + " source views");
  SEMSLAM_RETURN_IF_ERROR(check_image(ref, "PatchMatch reference"));
  for (size_t j = 0; j < sources.size(); ++j)
    SEMSLAM_RETURN_IF_ERROR(check_image(sources[j], "PatchMatch source " + std::to_string(j)));
  if (domain.min_depth.width() != ref.gray.width() || domain.min_depth.height() != ref.gray.height() ||
      domain.max_depth.width() != ref.gray.width() || domain.max_depth.height() != ref.gray.height())
    return InvalidArgument("PatchMatch: the depth domain must have the reference image's size");
  for (size_t i = 0; i < domain.min_depth.num_pixels(); ++i) {
    const float a = domain.min_depth.data()[i], b = domain.max_depth.data()[i];
    if (!(a > 0 && b > a && std::isfinite(b))) return InvalidArgument("PatchMatch: depth domain needs 0 < min < max");
  }
  return Status::Ok();
}

}  // namespace

Image<float> GrayFloat(const Image<uint8_t>& image) {
  Image<float> g(image.width(), image.height(), 1);
  const int c = image.channels();
  for (int y = 0; y < image.height(); ++y) {
    const uint8_t* s = image.row(y);
    for (int x = 0; x < image.width(); ++x) {
      const float v = c >= 3 ? 0.299f * s[x * c] + 0.587f * s[x * c + 1] + 0.114f * s[x * c + 2] : s[x * c];
      g.at(x, y) = v / 255.0f;
    }
  }
  return g;
}

Status PatchMatchOptions::Check() const {
  if (window_radius < 1 || window_step < 1) return InvalidArgument("PatchMatch: window_radius and window_step >= 1");
  const int side = 2 * window_radius / window_step + 1;
  if (side * side > kPmMaxSamples)
    return InvalidArgument("PatchMatch: window has more than " + std::to_string(kPmMaxSamples) +
                           " samples (raise window_step or lower window_radius)");
  if (!(sigma_spatial_px > 0 && sigma_color > 0)) return InvalidArgument("PatchMatch: sigmas must be positive");
  if (iterations < 0 || top_k < 1 || sweep_planes < 0 || num_threads < 0)
    return InvalidArgument("PatchMatch: iterations, sweep_planes, num_threads >= 0 and top_k >= 1 expected");
  if (!(max_normal_angle_deg > 0 && max_normal_angle_deg < 90))
    return InvalidArgument("PatchMatch: max_normal_angle_deg must be in (0, 90)");
  if (pyramid_levels < 1 || min_level_width_px < 8 || fine_iterations < 0 || fine_first_scale < 0)
    return InvalidArgument("PatchMatch: pyramid_levels >= 1, min_level_width_px >= 8, fine_iterations >= 0 and "
                           "fine_first_scale >= 0 expected");
  if (!(geom_weight >= 0 && geom_max_error > 0 && geom_depth_tolerance > 0) || geom_iterations < 0)
    return InvalidArgument("PatchMatch: geom_weight >= 0, geom_max_error > 0, geom_depth_tolerance > 0 and "
                           "geom_iterations >= 0 expected");
  return Status::Ok();
}

Expected<PatchMatchResult> RunPatchMatch(const MvsImage& reference, const std::vector<MvsImage>& sources,
                                         const DepthDomain& domain, const PatchMatchOptions& options) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  SEMSLAM_RETURN_IF_ERROR(PmCheckInputs(reference, sources, domain));
  std::unique_ptr<tbb::global_control> limit;
  if (options.num_threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                  static_cast<size_t>(options.num_threads));
  const std::vector<PmLevelInput> levels = PmBuildPyramid(reference, sources, domain, options);
  PatchMatchResult coarse;
  Eigen::Matrix3f coarse_k_inv = Eigen::Matrix3f::Identity();
  for (int l = static_cast<int>(levels.size()) - 1; l >= 0; --l) {
    const PmLevelInput& in = levels[static_cast<size_t>(l)];
    const int w = in.ref_gray.width(), h = in.ref_gray.height();
    PatchMatchResult out;
    out.depth = DepthImage(w, h, 1, 0.0f);
    out.normal = Image<float>(w, h, 3, 0.0f);
    out.cost = Image<float>(w, h, 1, kPmMaxCost);
    Image<uint32_t> views(w, h, 1, 0u);
    PmState st = PmMakeState(in, reference.world_from_cam, sources, options, l);
    st.refine_only = l + 1 < static_cast<int>(levels.size());
    st.out = &out;
    st.views = &views;
    if (l + 1 == static_cast<int>(levels.size())) {
      PmForPixels(w, h, -1, [&](int x, int y, PmWindow* win) { PmInitPixel(st, x, y, win); });
      PmIterate(st, options.iterations, 0);
    } else {
      PmForPixels(w, h, -1,
                  [&](int x, int y, PmWindow* win) { PmUpsamplePixel(st, coarse, coarse_k_inv, x, y, win); });
      PmIterate(st, options.fine_iterations, options.fine_first_scale);
    }
    coarse = std::move(out);
    coarse_k_inv = st.k_inv;
  }
  return coarse;
}

Expected<PatchMatchResult> RunPatchMatchGeometric(const MvsImage& reference, const std::vector<MvsImage>& sources,
                                                  const DepthDomain& domain, const PatchMatchOptions& options,
                                                  const PatchMatchResult& initial,
                                                  const std::vector<PosedDepth>& neighbours) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  SEMSLAM_RETURN_IF_ERROR(PmCheckInputs(reference, sources, domain));
  const int w = reference.gray.width(), h = reference.gray.height();
  if (initial.depth.width() != w || initial.depth.height() != h || initial.normal.width() != w ||
      initial.normal.height() != h || initial.normal.channels() != 3)
    return InvalidArgument("PatchMatch geometric pass: the initial maps must have the reference image's size");
  for (size_t j = 0; j < neighbours.size(); ++j) {
    const PosedDepth& n = neighbours[j];
    if (Status s = n.camera.Check(); !s.ok()) return s;
    if (n.camera.HasDistortion() || n.depth.width() != n.camera.width || n.depth.height() != n.camera.height ||
        n.depth.width() < 2 || n.depth.height() < 2)
      return InvalidArgument("PatchMatch geometric pass: neighbour " + std::to_string(j) +
                             " needs a pinhole camera and a depth map of its size (at least 2x2)");
  }
  std::unique_ptr<tbb::global_control> limit;
  if (options.num_threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                  static_cast<size_t>(options.num_threads));
  PatchMatchOptions one_level = options;
  one_level.pyramid_levels = 1;
  const std::vector<PmLevelInput> levels = PmBuildPyramid(reference, sources, domain, one_level);
  PatchMatchResult out;
  out.depth = DepthImage(w, h, 1, 0.0f);
  out.normal = Image<float>(w, h, 3, 0.0f);
  out.cost = Image<float>(w, h, 1, kPmMaxCost);
  Image<float> photo(w, h, 1, kPmMaxCost);
  Image<uint32_t> views(w, h, 1, 0u);
  PmState st = PmMakeState(levels[0], reference.world_from_cam, sources, options, kPmGeomLevel);
  PmAddGeomViews(&st, reference.camera, reference.world_from_cam, neighbours, options);
  st.refine_only = true;
  st.out = &out;
  st.photo = &photo;
  st.views = &views;
  PmForPixels(w, h, -1, [&](int x, int y, PmWindow* win) { PmGeomInitPixel(st, initial, x, y, win); });
  PmIterate(st, options.geom_iterations, options.fine_first_scale);
  out.cost = std::move(photo);
  return out;
}

}  // namespace semslam::mvs
