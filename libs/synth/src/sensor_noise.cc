#include "semslam/synth/sensor_noise.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "random.h"

namespace semslam::synth {

using internal::HashNormal;
using internal::HashUniform;

Status DepthNoiseOptions::Check() const {
  if (!(axial_a_m >= 0) || !(axial_b_per_m >= 0) || !(axial_angle_c >= 0) || !(lateral_sigma_px >= 0) ||
      !std::isfinite(axial_a_m) || !std::isfinite(axial_b_per_m) || !std::isfinite(axial_angle_c))
    return InvalidArgument("depth noise coefficients must be finite and >= 0");
  // The jittered read position is rounded to an int: keep the offset far inside its range.
  if (!(lateral_sigma_px <= 1000)) return InvalidArgument("depth noise lateral_sigma_px must be in [0, 1000] pixels");
  if (!(baseline_m > 0)) return InvalidArgument("depth noise baseline must be positive");
  if (disparity_subpixel < 0) return InvalidArgument("disparity_subpixel must be >= 0");
  if (!(max_incidence_deg > 0 && max_incidence_deg <= 90)) return InvalidArgument("max_incidence_deg must be in (0, 90]");
  if (edge_dropout_prob < 0 || edge_dropout_prob > 1 || random_dropout_prob < 0 || random_dropout_prob > 1)
    return InvalidArgument("dropout probabilities must be in [0, 1]");
  if (!(min_range_m >= 0 && max_range_m > min_range_m)) return InvalidArgument("depth range must satisfy 0 <= min < max");
  return Status::Ok();
}

Status ColorNoiseOptions::Check() const {
  if (!(sigma >= 0 && sigma < 100)) return InvalidArgument("colour noise sigma must be in [0, 100)");
  return Status::Ok();
}

DepthImage ApplyDepthNoise(const DepthImage& depth, const Image<float>& cos_inc, const Camera& camera,
                           const DepthNoiseOptions& o, uint64_t seed, uint64_t frame) {
  const int W = depth.width(), H = depth.height();
  DepthImage out(W, H, 1, 0.f);
  const double cos_limit = std::cos(o.max_incidence_deg * M_PI / 180.0);
  const uint64_t s = internal::HashCombine(seed, 0xDE9711ull);
  tbb::parallel_for(tbb::blocked_range<int>(0, H, 8), [&](const tbb::blocked_range<int>& r) {
    for (int y = r.begin(); y != r.end(); ++y) {
      for (int x = 0; x < W; ++x) {
        const uint64_t pix = static_cast<uint64_t>(y) * W + x;
        // Lateral noise: read the depth from a jittered position.
        const int sx = std::clamp(x + static_cast<int>(std::lround(o.lateral_sigma_px * HashNormal(s, frame, pix, 0))), 0, W - 1);
        const int sy = std::clamp(y + static_cast<int>(std::lround(o.lateral_sigma_px * HashNormal(s, frame, pix, 1))), 0, H - 1);
        const double z = depth.at(sx, sy);
        if (!(z > 0) || z < o.min_range_m || z > o.max_range_m) continue;
        const double c = cos_inc.empty() ? 1.0 : std::clamp<double>(cos_inc.at(sx, sy), 0.0, 1.0);
        if (c < cos_limit) continue;
        // Depth discontinuity: any 4-neighbour with a large jump.
        bool edge = false;
        const int nx[4] = {sx - 1, sx + 1, sx, sx}, ny[4] = {sy, sy, sy - 1, sy + 1};
        for (int k = 0; k < 4; ++k) {
          if (nx[k] < 0 || ny[k] < 0 || nx[k] >= W || ny[k] >= H) continue;
          const double zn = depth.at(nx[k], ny[k]);
          if (!(zn > 0) || std::abs(zn - z) > o.edge_jump_m) edge = true;
        }
        if (edge && HashUniform(s, frame, pix, 2) < o.edge_dropout_prob) continue;
        if (HashUniform(s, frame, pix, 3) < o.random_dropout_prob) continue;
        const double theta = std::acos(c);
        const double angle_term = theta * theta / std::max(1e-6, (M_PI / 2 - theta) * (M_PI / 2 - theta));
        const double sigma = o.axial_a_m + o.axial_b_per_m * (z - o.axial_z0_m) * (z - o.axial_z0_m) +
                             o.axial_angle_c / std::sqrt(z) * angle_term;
        double zn = z + sigma * HashNormal(s, frame, pix, 4);
        if (o.disparity_subpixel > 0 && zn > 0) {
          const double fb = camera.fx * o.baseline_m;
          const double d = std::round(fb / zn * o.disparity_subpixel) / o.disparity_subpixel;
          zn = d > 0 ? fb / d : 0.0;
        }
        if (zn < o.min_range_m || zn > o.max_range_m) continue;
        out.at(x, y) = static_cast<float>(zn);
      }
    }
  });
  return out;
}

void ApplyColorNoise(ColorImage* color, const ColorNoiseOptions& o, uint64_t seed, uint64_t frame) {
  if (color->empty() || o.sigma <= 0) return;
  const uint64_t s = internal::HashCombine(seed, 0xC0104ull);
  uint8_t* d = color->data();
  const size_t n = color->buffer().size();
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 65536), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i != r.end(); ++i) {
      const double v = d[i] + o.sigma * HashNormal(s, frame, i);
      d[i] = static_cast<uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  });
}

}  // namespace semslam::synth
