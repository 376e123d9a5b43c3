#include "semslam/mvs/patch_match.h"

#include <algorithm>
#include <array>
#include <cmath>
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
constexpr int kPmMaxViews = 32;
constexpr float kPmMaxCost = 2.0f;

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

struct PmWindow {
  int count = 0;
  std::array<float, kPmMaxSamples> dx{}, dy{}, value{}, weight{};
  float sum_w = 0, mean = 0, var = 0;
};

struct PmState {
  const MvsImage* ref = nullptr;
  const DepthDomain* domain = nullptr;
  const PatchMatchOptions* options = nullptr;
  std::vector<PmSource> sources;
  Image<uint32_t>* views = nullptr;  // per pixel: the views of the current hypothesis' top_k
  Eigen::Matrix3f k_inv;
  int top_k = 1;
  PatchMatchResult* out = nullptr;
};

float PmBilinear(const Image<float>& im, float x, float y, bool* ok) {
  if (!(x >= 0.0f && y >= 0.0f && x <= static_cast<float>(im.width() - 1) && y <= static_cast<float>(im.height() - 1))) {
    *ok = false;
    return 0.0f;
  }
  const int x0 = std::min(static_cast<int>(x), im.width() - 2), y0 = std::min(static_cast<int>(y), im.height() - 2);
  const float fx = x - static_cast<float>(x0), fy = y - static_cast<float>(y0);
  const float* r0 = im.row(y0) + x0;
  const float* r1 = im.row(y0 + 1) + x0;
  return (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]);
}

// The reference window at (x, y): samples inside the image with their bilateral weights.
void PmFillWindow(const PmState& st, int x, int y, PmWindow* w) {
  const PatchMatchOptions& o = *st.options;
  const Image<float>& im = st.ref->gray;
  const float centre = im.at(x, y);
  const float inv_s = 1.0f / static_cast<float>(2 * o.sigma_spatial_px * o.sigma_spatial_px);
  const float inv_c = 1.0f / static_cast<float>(2 * o.sigma_color * o.sigma_color);
  w->count = 0;
  float sw = 0, swv = 0, swvv = 0;
  for (int dy = -o.window_radius; dy <= o.window_radius; dy += o.window_step) {
    for (int dx = -o.window_radius; dx <= o.window_radius; dx += o.window_step) {
      if (!im.Contains(x + dx, y + dy)) continue;
      const float v = im.at(x + dx, y + dy);
      const float dc = v - centre;
      const float wt = std::exp(-static_cast<float>(dx * dx + dy * dy) * inv_s - dc * dc * inv_c);
      const int i = w->count++;
      w->dx[i] = static_cast<float>(x + dx);
      w->dy[i] = static_cast<float>(y + dy);
      w->value[i] = v;
      w->weight[i] = wt;
      sw += wt, swv += wt * v, swvv += wt * v * v;
    }
  }
  w->sum_w = sw;
  w->mean = swv / sw;
  w->var = swvv / sw - w->mean * w->mean;
}

Eigen::Vector3f PmRay(const PmState& st, int x, int y) {
  return st.k_inv * Eigen::Vector3f(static_cast<float>(x), static_cast<float>(y), 1.0f);
}

// 1 - weighted NCC of the window warped into one source by the hypothesis' plane.
float PmViewCost(const PmWindow& w, const PmSource& s, const Eigen::Vector3f& m, float plane_c) {
  const Eigen::Matrix3f h = s.a + s.b * m.transpose() / plane_c;
  float sw = 0, sws = 0, swss = 0, swrs = 0;
  for (int i = 0; i < w.count; ++i) {
    const float qx = w.dx[i], qy = w.dy[i];
    const float hz = h(2, 0) * qx + h(2, 1) * qy + h(2, 2);
    if (!(hz > 1e-6f)) return kPmMaxCost;
    const float u = (h(0, 0) * qx + h(0, 1) * qy + h(0, 2)) / hz;
    const float v = (h(1, 0) * qx + h(1, 1) * qy + h(1, 2)) / hz;
    bool ok = true;
    const float sv = PmBilinear(*s.image, u, v, &ok);
    if (!ok) return kPmMaxCost;
    const float wt = w.weight[i];
    sw += wt, sws += wt * sv, swss += wt * sv * sv, swrs += wt * sv * w.value[i];
  }
  const float ms = sws / sw;
  const float vs = swss / sw - ms * ms;
  const float cov = swrs / sw - ms * w.mean;
  if (vs < 1e-6f || w.var < 1e-6f) return kPmMaxCost;
  return std::clamp(1.0f - cov / std::sqrt(vs * w.var), 0.0f, kPmMaxCost);
}

// Multi-view cost: the mean of the top_k lowest view costs. With a view mask (per-pixel view
// selection) only the masked views are evaluated and averaged; without one (mask 0) every view is
// evaluated and *selected receives the mask of the top_k views.
float PmCost(const PmState& st, const PmWindow& w, const Eigen::Vector3f& ray, const PmHyp& h, uint32_t mask,
             uint32_t* selected) {
  const float plane_c = h.normal.dot(ray * h.depth);
  if (!(plane_c < 0.0f)) return kPmMaxCost;
  const Eigen::Vector3f m = st.k_inv.transpose() * h.normal;
  const int n = static_cast<int>(st.sources.size());
  if (mask != 0) {
    float sum = 0;
    int count = 0;
    for (int j = 0; j < n; ++j)
      if (mask & (1u << j)) sum += PmViewCost(w, st.sources[j], m, plane_c), ++count;
    return sum / static_cast<float>(count);
  }
  std::array<std::pair<float, int>, kPmMaxViews> costs{};
  for (int j = 0; j < n; ++j) costs[j] = {PmViewCost(w, st.sources[j], m, plane_c), j};
  std::partial_sort(costs.begin(), costs.begin() + st.top_k, costs.begin() + n);
  float sum = 0;
  uint32_t sel = 0;
  for (int j = 0; j < st.top_k; ++j) sum += costs[j].first, sel |= 1u << costs[j].second;
  if (selected) *selected = sel;
  return sum / static_cast<float>(st.top_k);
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

void PmSetHyp(PatchMatchResult* r, int x, int y, const PmHyp& h, float cost) {
  r->depth.at(x, y) = h.depth;
  for (int c = 0; c < 3; ++c) r->normal.at(x, y, c) = h.normal(c);
  r->cost.at(x, y) = cost;
}

void PmInitPixel(const PmState& st, int x, int y, PmWindow* w) {
  const PatchMatchOptions& o = *st.options;
  const float dmin = st.domain->min_depth.at(x, y), dmax = st.domain->max_depth.at(x, y);
  const Eigen::Vector3f ray = PmRay(st, x, y);
  const Eigen::Vector3f ray_unit = ray.normalized();
  const float min_cos = static_cast<float>(std::cos(o.max_normal_angle_deg * M_PI / 180.0));
  PmFillWindow(st, x, y, w);
  PmRng rng = PmMakeRng(o.seed, x, y, -1);
  PmHyp best{PmRandomDepth(rng, dmin, dmax), PmRandomNormal(rng, ray_unit, min_cos)};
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
  PmSetHyp(st.out, x, y, best, best_cost);
  st.views->at(x, y) = sel;
}

// Candidates of one update: propagation from the other colour, then random and perturbed planes.
int PmCandidates(const PmState& st, int x, int y, int iteration, const PmHyp& cur, const Eigen::Vector3f& ray,
                 std::array<PmHyp, 16>* cand) {
  static constexpr int kOff[8][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}, {-5, 0}, {5, 0}, {0, -5}, {0, 5}};
  const PatchMatchOptions& o = *st.options;
  const PatchMatchResult& r = *st.out;
  const float dmin = st.domain->min_depth.at(x, y), dmax = st.domain->max_depth.at(x, y);
  const Eigen::Vector3f ray_unit = ray.normalized();
  const float min_cos = static_cast<float>(std::cos(o.max_normal_angle_deg * M_PI / 180.0));
  int n = 0;
  for (const auto& off : kOff) {
    const int qx = x + off[0], qy = y + off[1];
    if (!r.depth.Contains(qx, qy)) continue;
    const PmHyp q = PmGetHyp(r, qx, qy);
    const float c = q.normal.dot(PmRay(st, qx, qy) * q.depth);
    const float den = q.normal.dot(ray);
    if (!(den < 0.0f) || !PmNormalOk(q.normal, ray_unit, min_cos)) continue;
    const float d = c / den;
    if (d >= dmin && d <= dmax) (*cand)[n++] = {d, q.normal};
  }
  PmRng rng = PmMakeRng(o.seed, x, y, iteration);
  const float scale = std::pow(0.5f, static_cast<float>(iteration));
  const auto perturb_depth = [&](float s) {
    return std::clamp(cur.depth * (1.0f + s * (2.0f * rng.Uniform() - 1.0f)), dmin, dmax);
  };
  const auto perturb_normal = [&](float s) {
    Eigen::Vector3f p = (cur.normal + s * Eigen::Vector3f(rng.Gauss(), rng.Gauss(), rng.Gauss())).normalized();
    return PmNormalOk(p, ray_unit, min_cos) ? p : cur.normal;
  };
  const float rand_d = PmRandomDepth(rng, dmin, dmax);
  const Eigen::Vector3f rand_n = PmRandomNormal(rng, ray_unit, min_cos);
  (*cand)[n++] = {rand_d, rand_n};
  (*cand)[n++] = {rand_d, cur.normal};
  (*cand)[n++] = {cur.depth, rand_n};
  (*cand)[n++] = {perturb_depth(0.1f * scale), cur.normal};
  (*cand)[n++] = {cur.depth, perturb_normal(0.3f * scale)};
  (*cand)[n++] = {perturb_depth(0.05f * scale), perturb_normal(0.15f * scale)};
  (*cand)[n++] = {perturb_depth(0.01f * scale), perturb_normal(0.05f * scale)};
  return n;
}

// Candidates are scored on the pixel's selected views (a candidate's cost there is at least its
// top_k cost over all views); the winner is then re-scored on all views, which also reselects them.
void PmUpdatePixel(const PmState& st, int x, int y, int iteration, PmWindow* w) {
  const Eigen::Vector3f ray = PmRay(st, x, y);
  PmHyp best = PmGetHyp(*st.out, x, y);
  float best_cost = st.out->cost.at(x, y);
  const uint32_t mask = st.views->at(x, y);
  std::array<PmHyp, 16> cand;
  const int n = PmCandidates(st, x, y, iteration, best, ray, &cand);
  PmFillWindow(st, x, y, w);
  bool changed = false;
  for (int i = 0; i < n; ++i) {
    const float c = PmCost(st, *w, ray, cand[i], mask, nullptr);
    if (c < best_cost) best = cand[i], best_cost = c, changed = true;
  }
  uint32_t sel = mask;
  if (changed) best_cost = PmCost(st, *w, ray, best, 0, &sel);
  PmSetHyp(st.out, x, y, best, best_cost);
  st.views->at(x, y) = sel;
}

// colour < 0: initialisation of every pixel; else the pixels with (x + y) % 2 == colour.
void PmSweep(const PmState& st, int colour, int iteration) {
  const int h = st.ref->gray.height(), wd = st.ref->gray.width();
  tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
    PmWindow w;
    for (int y = rows.begin(); y < rows.end(); ++y) {
      if (colour < 0) {
        for (int x = 0; x < wd; ++x) PmInitPixel(st, x, y, &w);
      } else {
        for (int x = (y + colour) % 2; x < wd; x += 2) PmUpdatePixel(st, x, y, iteration, &w);
      }
    }
  });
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
  return Status::Ok();
}

Expected<PatchMatchResult> RunPatchMatch(const MvsImage& reference, const std::vector<MvsImage>& sources,
                                         const DepthDomain& domain, const PatchMatchOptions& options) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  SEMSLAM_RETURN_IF_ERROR(PmCheckInputs(reference, sources, domain));
  const int w = reference.gray.width(), h = reference.gray.height();
  PatchMatchResult out;
  out.depth = DepthImage(w, h, 1, 0.0f);
  out.normal = Image<float>(w, h, 3, 0.0f);
  out.cost = Image<float>(w, h, 1, kPmMaxCost);
  PmState st;
  st.ref = &reference;
  st.domain = &domain;
  st.options = &options;
  st.out = &out;
  Image<uint32_t> views(w, h, 1, 0u);
  st.views = &views;
  st.k_inv = reference.camera.K().inverse().cast<float>();
  st.top_k = std::min<int>(options.top_k, static_cast<int>(sources.size()));
  for (const MvsImage& s : sources) {
    const Rigid3d src_from_ref = s.world_from_cam.Inverse() * reference.world_from_cam;
    const Eigen::Matrix3d k_src = s.camera.K();
    PmSource ps;
    ps.image = &s.gray;
    ps.a = (k_src * src_from_ref.rotation.toRotationMatrix() * reference.camera.K().inverse()).cast<float>();
    ps.b = (k_src * src_from_ref.translation).cast<float>();
    st.sources.push_back(ps);
  }
  std::unique_ptr<tbb::global_control> limit;
  if (options.num_threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                  static_cast<size_t>(options.num_threads));
  PmSweep(st, -1, 0);
  for (int it = 0; it < options.iterations; ++it) {
    PmSweep(st, 0, it);
    PmSweep(st, 1, it);
  }
  return out;
}

}  // namespace semslam::mvs
