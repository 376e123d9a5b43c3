// synth_docs_images OUT_DIR [FRAME]: renders frame FRAME (default 45) of the default indoor
// sequence (`dataset synth` defaults, seed 1) as synth_color.png, synth_depth.png (rainbow
// colour map from the frame's nearest to farthest depth, black = invalid) and synth_labels.png (label-set colours).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "semslam/core/label_set.h"
#include "semslam/io/image_io.h"
#include "semslam/synth/renderer.h"
#include "semslam/synth/synth.h"

using namespace semslam;

namespace {
std::array<uint8_t, 3> ColorMap(double t) {
  // Piecewise-linear approximation of a perceptual rainbow (blue -> cyan -> green -> yellow -> red).
  t = std::clamp(t, 0.0, 1.0);
  const double stops[5][3] = {{48, 18, 59}, {40, 160, 230}, {90, 230, 90}, {250, 190, 40}, {180, 20, 10}};
  const double x = t * 4;
  const int i = std::min(3, static_cast<int>(x));
  const double f = x - i;
  std::array<uint8_t, 3> c;
  for (int k = 0; k < 3; ++k) c[k] = static_cast<uint8_t>(stops[i][k] + (stops[i + 1][k] - stops[i][k]) * f + 0.5);
  return c;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: synth_docs_images OUT_DIR [FRAME]\n");
    return 2;
  }
  const std::filesystem::path out = argv[1];
  const int frame = argc > 2 ? std::atoi(argv[2]) : 45;
  synth::SynthOptions o;
  o.out_dir = out;
  o.frames = std::max(frame + 1, 2);
  auto setup = synth::PrepareSynth(o);
  if (!setup.ok()) {
    std::fprintf(stderr, "%s\n", setup.status().ToString().c_str());
    return 1;
  }
  const synth::Renderer renderer(setup->scene);
  const auto f = renderer.Render(synth::RenderCamera(setup->camera), setup->WorldFromCam(setup->frame_stamps_ns[frame]));
  const int W = f.depth.width(), H = f.depth.height();
  ColorImage depth(W, H, 3, 0), labels(W, H, 3, 0);
  const LabelSet set = IndoorLabelSet();
  float dmin = 1e9f, dmax = 0.f;
  for (const float d : f.depth.buffer())
    if (d > 0) dmin = std::min(dmin, d), dmax = std::max(dmax, d);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const float d = f.depth.at(x, y);
      const auto c = d > 0 ? ColorMap((d - dmin) / std::max(1e-3f, dmax - dmin)) : std::array<uint8_t, 3>{0, 0, 0};
      const auto l = set.Color(f.labels.at(x, y));
      for (int k = 0; k < 3; ++k) depth.at(x, y, k) = c[k], labels.at(x, y, k) = l[k];
    }
  std::filesystem::create_directories(out);
  for (const auto& [name, img] : {std::pair<const char*, const ColorImage*>{"synth_color.png", &f.color},
                                  {"synth_depth.png", &depth}, {"synth_labels.png", &labels}}) {
    if (Status s = io::WriteColorImage(out / name, *img); !s.ok()) {
      std::fprintf(stderr, "%s\n", s.ToString().c_str());
      return 1;
    }
  }
  std::printf("wrote %s/synth_{color,depth,labels}.png (frame %d, depth colour map %.2f m (blue) to %.2f m (red))\n",
              out.string().c_str(), frame, dmin, dmax);
  return 0;
}
