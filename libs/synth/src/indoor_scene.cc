#include "semslam/synth/indoor_scene.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "random.h"
#include "semslam/core/label_set.h"

namespace semslam::synth {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
using internal::Rng;
namespace L = semslam::indoor;

using Rgb = std::array<float, 3>;

Rgb Jitter(Rng& rng, const Rgb& c, double amount) {
  Rgb o;
  const double common = rng.Uniform(-amount, amount);
  for (int k = 0; k < 3; ++k) o[k] = static_cast<float>(std::clamp(c[k] + common + rng.Uniform(-amount, amount) * 0.5, 0.03, 0.97));
  return o;
}

const Rgb& Pick(Rng& rng, const std::vector<Rgb>& v) { return v[rng.UniformInt(0, static_cast<int>(v.size()) - 1)]; }

struct Footprint {  // axis-aligned, world xy
  Vector2d min, max;
  bool Overlaps(const Footprint& o, double margin) const {
    return min.x() < o.max.x() + margin && o.min.x() < max.x() + margin && min.y() < o.max.y() + margin &&
           o.min.y() < max.y() + margin;
  }
};

struct Wall {
  Vector3d origin, along, inward;  // floor-level start, unit direction, unit inward normal
  double length = 0;
  double yaw = 0;  // yaw of a frame with x = along, y = inward
};

struct Opening {
  int wall = 0;
  double u0 = 0, u1 = 0, z0 = 0, z1 = 0;
  bool door = false;
};

class IndoorBuilder {
 public:
  IndoorBuilder(const IndoorSceneOptions& o, uint64_t seed) : o_(o), rng_(seed), seed_(seed) {}

  Expected<Scene> Build() {
    scene_.kind = "indoor";
    W_ = rng_.Uniform(o_.min_room_size_m, o_.max_room_size_m);
    D_ = rng_.Uniform(o_.min_room_size_m, o_.max_room_size_m);
    H_ = rng_.Uniform(o_.min_height_m, o_.max_height_m);
    walls_ = {Wall{Vector3d(0, 0, 0), Vector3d(1, 0, 0), Vector3d(0, 1, 0), W_, 0},
              Wall{Vector3d(W_, 0, 0), Vector3d(0, 1, 0), Vector3d(-1, 0, 0), D_, M_PI / 2},
              Wall{Vector3d(W_, D_, 0), Vector3d(-1, 0, 0), Vector3d(0, -1, 0), W_, M_PI},
              Wall{Vector3d(0, D_, 0), Vector3d(0, -1, 0), Vector3d(1, 0, 0), D_, 3 * M_PI / 2}};
    const double fx = std::max(0.5, W_ / 2 - o_.furniture_ring_m), fy = std::max(0.5, D_ / 2 - o_.furniture_ring_m);
    scene_.free_space = Eigen::AlignedBox3d(Vector3d(W_ / 2 - fx, D_ / 2 - fy, 0), Vector3d(W_ / 2 + fx, D_ / 2 + fy, H_));
    free_ = Footprint{Vector2d(W_ / 2 - fx, D_ / 2 - fy), Vector2d(W_ / 2 + fx, D_ / 2 + fy)};
    ts_ = o_.texture_scale_m;
    scene_.light_dir_world = Vector3d(rng_.Uniform(-0.5, 0.5), rng_.Uniform(-0.5, 0.5), 1.0).normalized();

    PlanOpenings();
    BuildFloorCeiling();
    for (int w = 0; w < 4; ++w) BuildWall(w);
    BuildOpenings();
    PlaceFurniture();
    UpdateBounds(&scene_);
    return std::move(scene_);
  }

 private:
  // The yaw of object `id`'s own frame (its box, SceneObject::yaw) from the pose it was built in.
  void SetYaw(uint32_t id, const Rigid3d& pose) {
    const Eigen::Matrix3d r = pose.rotation.toRotationMatrix();
    scene_.objects[id - 1].yaw = std::atan2(r(1, 0), r(0, 0));
  }
  void SetYaw(uint32_t id, double yaw) { SetYaw(id, Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Vector3d::UnitZ())), Vector3d::Zero())); }

  FaceTag Tag(uint16_t label, uint32_t instance, const Material& m) {
    Material mm = m;
    mm.seed = static_cast<uint32_t>(rng_.Next());
    return FaceTag{AddMaterial(&scene_, mm), label, instance};
  }
  Material Mat(Pattern p, const Rgb& base, const Rgb& accent, double scale, double contrast) {
    Material m;
    m.pattern = p;
    m.base = base;
    m.accent = accent;
    m.scale_m = static_cast<float>(scale);
    m.contrast = static_cast<float>(contrast);
    return m;
  }

  void PlanOpenings() {
    const int door_wall = rng_.UniformInt(0, 3);
    const double dw = rng_.Uniform(0.85, 1.0), dh = std::min(H_ - 0.3, rng_.Uniform(2.0, 2.15));
    const double du = rng_.Uniform(0.4, walls_[door_wall].length - 0.4 - dw);
    openings_.push_back({door_wall, du, du + dw, 0.0, dh, true});
    std::vector<int> others;
    for (int w = 0; w < 4; ++w)
      if (w != door_wall) others.push_back(w);
    const int n = std::clamp(o_.windows, 1, 3);
    for (int i = 0; i < n; ++i) {
      const int w = others[(i + rng_.UniformInt(0, 2)) % 3];
      const double ww = rng_.Uniform(0.9, 1.5), z0 = rng_.Uniform(0.85, 1.0), z1 = std::min(H_ - 0.25, z0 + rng_.Uniform(1.1, 1.4));
      for (int attempt = 0; attempt < 20; ++attempt) {
        const double u0 = rng_.Uniform(0.4, walls_[w].length - 0.4 - ww);
        bool ok = true;
        for (const auto& op : openings_)
          if (op.wall == w && u0 < op.u1 + 0.3 && op.u0 < u0 + ww + 0.3) ok = false;
        if (ok) {
          openings_.push_back({w, u0, u0 + ww, z0, z1, false});
          break;
        }
      }
    }
  }

  Vector3d WallPoint(int w, double u, double z, double out = 0) const {
    const Wall& wl = walls_[w];
    return wl.origin + u * wl.along + Vector3d(0, 0, z) - out * wl.inward;
  }

  void BuildFloorCeiling() {
    const uint32_t floor_id = AddObject(&scene_, L::kFloor, "floor");
    const bool wood = rng_.Bernoulli(0.5);
    const Material fm = wood ? Mat(Pattern::kWood, Jitter(rng_, Pick(rng_, {{0.55f, 0.38f, 0.22f}, {0.7f, 0.55f, 0.38f}, {0.42f, 0.3f, 0.2f}}), 0.05),
                                   {0.3f, 0.2f, 0.12f}, ts_, 0.4)
                             : Mat(Pattern::kTiles, Jitter(rng_, Pick(rng_, {{0.75f, 0.72f, 0.66f}, {0.55f, 0.58f, 0.6f}, {0.7f, 0.6f, 0.5f}}), 0.05),
                                   {0.25f, 0.25f, 0.25f}, ts_, 0.4);
    const FaceTag ft = Tag(L::kFloor, floor_id, fm);
    AddQuad(&scene_, Vector3d(0, 0, 0), Vector3d(W_, 0, 0), Vector3d(W_, D_, 0), Vector3d(0, D_, 0), ft);
    const uint32_t ceil_id = AddObject(&scene_, L::kCeiling, "ceiling");
    const Material cm = rng_.Bernoulli(0.5) ? Mat(Pattern::kPanels, Jitter(rng_, {0.85f, 0.85f, 0.82f}, 0.04), {0.5f, 0.5f, 0.5f}, ts_, 0.35)
                                            : Mat(Pattern::kPlaster, Jitter(rng_, {0.88f, 0.86f, 0.8f}, 0.04), {0.5f, 0.5f, 0.5f}, ts_, 0.4);
    const FaceTag ct = Tag(L::kCeiling, ceil_id, cm);
    AddQuad(&scene_, Vector3d(0, 0, H_), Vector3d(0, D_, H_), Vector3d(W_, D_, H_), Vector3d(W_, 0, H_), ct);
    // Ceiling lamp above the centre.
    const uint32_t lamp = AddObject(&scene_, L::kLamp, "lamp");
    const FaceTag lt = Tag(L::kLamp, lamp, Mat(Pattern::kMetal, Jitter(rng_, {0.8f, 0.75f, 0.6f}, 0.08), {0.4f, 0.4f, 0.4f}, ts_, 0.3));
    const Vector3d c(W_ / 2 + rng_.Uniform(-0.3, 0.3), D_ / 2 + rng_.Uniform(-0.3, 0.3), H_);
    AddCylinder(&scene_, c - Vector3d(0, 0, 0.45), 0.02, 0.02, 0.45, 6, lt);
    AddCylinder(&scene_, c - Vector3d(0, 0, 0.6), 0.28, 0.1, 0.18, 16, lt);
  }

  // Wall plane split on a grid of the openings' edges; cells inside openings are left out.
  void BuildWall(int w) {
    const uint32_t id = AddObject(&scene_, L::kWall, "wall");
    SetYaw(id, walls_[w].yaw);
    if (wall_mat_.pattern != Pattern::kPlaster || wall_color_set_ == false) {
      wall_mat_ = Mat(Pattern::kPlaster, Jitter(rng_, Pick(rng_, {{0.8f, 0.76f, 0.66f}, {0.62f, 0.7f, 0.75f}, {0.72f, 0.78f, 0.65f}, {0.82f, 0.7f, 0.62f}}), 0.04),
                      {0.4f, 0.4f, 0.4f}, ts_, 0.42);
      wall_color_set_ = true;
    }
    Material m = wall_mat_;
    m.base = Jitter(rng_, m.base, 0.03);
    const FaceTag tag = Tag(L::kWall, id, m);
    std::vector<double> us{0, walls_[w].length}, zs{0, H_};
    for (const auto& op : openings_) {
      if (op.wall != w) continue;
      us.push_back(op.u0), us.push_back(op.u1), zs.push_back(op.z0), zs.push_back(op.z1);
    }
    std::sort(us.begin(), us.end());
    us.erase(std::unique(us.begin(), us.end()), us.end());
    std::sort(zs.begin(), zs.end());
    zs.erase(std::unique(zs.begin(), zs.end()), zs.end());
    for (size_t i = 0; i + 1 < us.size(); ++i) {
      for (size_t j = 0; j + 1 < zs.size(); ++j) {
        const double um = 0.5 * (us[i] + us[i + 1]), zm = 0.5 * (zs[j] + zs[j + 1]);
        bool hole = false;
        for (const auto& op : openings_)
          if (op.wall == w && um > op.u0 && um < op.u1 && zm > op.z0 && zm < op.z1) hole = true;
        if (hole) continue;
        // Counter-clockwise seen from inside the room.
        AddQuad(&scene_, WallPoint(w, us[i], zs[j]), WallPoint(w, us[i], zs[j + 1]), WallPoint(w, us[i + 1], zs[j + 1]),
                WallPoint(w, us[i + 1], zs[j]), tag);
      }
    }
    wall_instances_.push_back(id);
    wall_tags_.push_back(tag);
  }

  void BuildOpenings() {
    const double r = 0.12;  // wall thickness (reveal depth)
    for (const auto& op : openings_) {
      const int w = op.wall;
      const FaceTag& wt = wall_tags_[w];
      // Reveals (wall class).
      if (op.z0 > 0) AddQuad(&scene_, WallPoint(w, op.u0, op.z0), WallPoint(w, op.u1, op.z0), WallPoint(w, op.u1, op.z0, r), WallPoint(w, op.u0, op.z0, r), wt);
      AddQuad(&scene_, WallPoint(w, op.u0, op.z1), WallPoint(w, op.u0, op.z1, r), WallPoint(w, op.u1, op.z1, r), WallPoint(w, op.u1, op.z1), wt);
      AddQuad(&scene_, WallPoint(w, op.u0, op.z0), WallPoint(w, op.u0, op.z0, r), WallPoint(w, op.u0, op.z1, r), WallPoint(w, op.u0, op.z1), wt);
      AddQuad(&scene_, WallPoint(w, op.u1, op.z0), WallPoint(w, op.u1, op.z1), WallPoint(w, op.u1, op.z1, r), WallPoint(w, op.u1, op.z0, r), wt);
      const Wall& wl = walls_[w];
      const Rigid3d wall_frame(Eigen::Quaterniond(Eigen::AngleAxisd(wl.yaw, Vector3d::UnitZ())), Vector3d::Zero());
      if (op.door) {
        const uint32_t id = AddObject(&scene_, L::kDoor, "door");
        SetYaw(id, wl.yaw);
        const FaceTag dt = Tag(L::kDoor, id, Mat(Pattern::kWood, Jitter(rng_, Pick(rng_, {{0.6f, 0.45f, 0.3f}, {0.85f, 0.85f, 0.82f}, {0.4f, 0.3f, 0.22f}}), 0.05), {0.3f, 0.22f, 0.15f}, ts_, 0.4));
        // Threshold (floor class) and the door panel at the back of the reveal.
        AddQuad(&scene_, WallPoint(w, op.u0, 0), WallPoint(w, op.u1, 0), WallPoint(w, op.u1, 0, r), WallPoint(w, op.u0, 0, r), FaceTag{wt.material, L::kFloor, 1});
        AddQuad(&scene_, WallPoint(w, op.u0, op.z0, r), WallPoint(w, op.u1, op.z0, r), WallPoint(w, op.u1, op.z1, r), WallPoint(w, op.u0, op.z1, r), dt);
        // Handle.
        const double hu = op.u1 - 0.1;
        AddBox(&scene_, Rigid3d(wall_frame.rotation, WallPoint(w, hu, 1.0, r - 0.04)), Vector3d(0.06, 0.03, 0.012), dt);
        door_zone_ = Footprint{(WallPoint(w, op.u0 - 0.2, 0)).head<2>().cwiseMin((WallPoint(w, op.u1 + 0.2, 0) + 1.0 * wl.inward).head<2>()),
                               (WallPoint(w, op.u0 - 0.2, 0)).head<2>().cwiseMax((WallPoint(w, op.u1 + 0.2, 0) + 1.0 * wl.inward).head<2>())};
      } else {
        const uint32_t id = AddObject(&scene_, L::kWindow, "window");
        SetYaw(id, wl.yaw);
        const FaceTag pane = Tag(L::kWindow, id, Mat(Pattern::kOutdoor, Jitter(rng_, {0.5f, 0.5f, 0.55f}, 0.05), {0.95f, 0.85f, 0.5f}, 0.06, 0.4));
        const FaceTag frame = Tag(L::kWindow, id, Mat(Pattern::kMetal, Jitter(rng_, {0.9f, 0.9f, 0.9f}, 0.04), {0.5f, 0.5f, 0.5f}, ts_, 0.2));
        AddQuad(&scene_, WallPoint(w, op.u0, op.z0, r), WallPoint(w, op.u1, op.z0, r), WallPoint(w, op.u1, op.z1, r), WallPoint(w, op.u0, op.z1, r), pane);
        // Cross bars in front of the pane.
        const double um = 0.5 * (op.u0 + op.u1), zm = 0.5 * (op.z0 + op.z1);
        AddBox(&scene_, Rigid3d(wall_frame.rotation, WallPoint(w, um, zm, r - 0.03)), Vector3d(0.025, 0.02, 0.5 * (op.z1 - op.z0)), frame);
        AddBox(&scene_, Rigid3d(wall_frame.rotation, WallPoint(w, um, zm, r - 0.03)), Vector3d(0.5 * (op.u1 - op.u0), 0.02, 0.025), frame);
        const Footprint fp{(WallPoint(w, op.u0 - 0.1, 0)).head<2>().cwiseMin((WallPoint(w, op.u1 + 0.1, 0) + 0.8 * wl.inward).head<2>()),
                           (WallPoint(w, op.u0 - 0.1, 0)).head<2>().cwiseMax((WallPoint(w, op.u1 + 0.1, 0) + 0.8 * wl.inward).head<2>())};
        window_zones_.push_back({fp, op.z0});
      }
    }
  }

  // ---- furniture ----
  struct Placement {
    Rigid3d world_from_local;  // local: x along the wall, y towards the room, z up, origin on the floor
    Footprint fp;
  };

  bool Fits(const Footprint& fp, double height) const {
    if (fp.min.x() < 0.01 || fp.min.y() < 0.01 || fp.max.x() > W_ - 0.01 || fp.max.y() > D_ - 0.01) return false;
    if (fp.Overlaps(free_, 0.05)) return false;
    if (fp.Overlaps(door_zone_, 0.0)) return false;
    for (const auto& wz : window_zones_)
      if (height > wz.second - 0.05 && fp.Overlaps(wz.first, 0.0)) return false;
    for (const auto& o : occupied_)
      if (fp.Overlaps(o, 0.04)) return false;
    return true;
  }

  // Footprint of a local rectangle [-w/2, w/2] x [-d/2, d/2] under a yaw-only pose.
  static Footprint FootprintOf(const Rigid3d& pose, double w, double d) {
    Footprint fp{Vector2d(1e9, 1e9), Vector2d(-1e9, -1e9)};
    for (int i = 0; i < 4; ++i) {
      const Vector3d p = pose * Vector3d((i & 1) ? w / 2 : -w / 2, (i & 2) ? d / 2 : -d / 2, 0);
      fp.min = fp.min.cwiseMin(p.head<2>());
      fp.max = fp.max.cwiseMax(p.head<2>());
    }
    return fp;
  }

  // Tries to put a w x d footprint against a random wall (gap from the wall), facing the room.
  bool PlaceAgainstWall(double w, double d, double h, double gap, Placement* out) {
    for (int attempt = 0; attempt < 300; ++attempt) {
      const int wi = rng_.UniformInt(0, 3);
      const Wall& wl = walls_[wi];
      if (wl.length < w + 0.05) continue;
      const double u = rng_.Uniform(w / 2 + 0.02, wl.length - w / 2 - 0.02);
      const Vector3d c = wl.origin + u * wl.along + (gap + d / 2) * wl.inward;
      const Rigid3d pose(Eigen::Quaterniond(Eigen::AngleAxisd(wl.yaw, Vector3d::UnitZ())), c);
      const Footprint fp = FootprintOf(pose, w, d);
      if (!Fits(fp, h)) continue;
      occupied_.push_back(fp);
      *out = {pose, fp};
      return true;
    }
    return false;
  }

  // Free-standing anywhere in the ring with a random yaw.
  bool PlaceFree(double w, double d, double h, Placement* out) {
    for (int attempt = 0; attempt < 300; ++attempt) {
      const Vector3d c(rng_.Uniform(0, W_), rng_.Uniform(0, D_), 0);
      const Vector2d to_centre = Vector2d(W_ / 2, D_ / 2) - c.head<2>();
      const double yaw = std::atan2(to_centre.y(), to_centre.x()) - M_PI / 2 + rng_.Uniform(-0.6, 0.6);
      const Rigid3d pose(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Vector3d::UnitZ())), c);
      const Footprint fp = FootprintOf(pose, w, d);
      if (!Fits(fp, h)) continue;
      occupied_.push_back(fp);
      *out = {pose, fp};
      return true;
    }
    return false;
  }

  // Places with shrinking sizes; returns the scale used (0 when it never fitted).
  double PlaceScaled(double w, double d, double h, double gap, bool against_wall, Placement* out) {
    for (double s : {1.0, 0.85, 0.7, 0.55}) {
      if (against_wall ? PlaceAgainstWall(w * s, d * s, h, gap, out) : PlaceFree(w * s, d * s, h, out)) return s;
    }
    return 0.0;
  }

  void LocalBox(const Rigid3d& pose, const Vector3d& centre, const Vector3d& half, const FaceTag& tag, double yaw = 0) {
    const Rigid3d local(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Vector3d::UnitZ())), centre);
    AddBox(&scene_, pose * local, half, tag);
  }

  const std::vector<Rgb> kFabrics{{0.55f, 0.2f, 0.2f}, {0.2f, 0.3f, 0.55f}, {0.3f, 0.45f, 0.3f}, {0.6f, 0.55f, 0.45f}, {0.45f, 0.45f, 0.5f}};
  const std::vector<Rgb> kWoods{{0.55f, 0.38f, 0.22f}, {0.7f, 0.55f, 0.38f}, {0.35f, 0.25f, 0.18f}, {0.8f, 0.78f, 0.72f}};

  Material Fabric() { return Mat(Pattern::kFabric, Jitter(rng_, Pick(rng_, kFabrics), 0.06), Jitter(rng_, {0.2f, 0.2f, 0.2f}, 0.05), ts_ * 0.75, 0.45); }
  Material Wood() { return Mat(Pattern::kWood, Jitter(rng_, Pick(rng_, kWoods), 0.05), {0.25f, 0.17f, 0.1f}, ts_, 0.4); }

  void Bed() {
    const double w = rng_.Uniform(1.9, 2.1), d = rng_.Uniform(1.2, 1.5), h = 0.55;
    Placement p;
    const double s = PlaceScaled(w, d, 1.0, 0.02, true, &p);
    if (s == 0) return;
    const double ws = w * s, ds = d * s;
    const uint32_t id = AddObject(&scene_, L::kBed, "bed");
    SetYaw(id, p.world_from_local);
    const FaceTag frame = Tag(L::kBed, id, Wood()), sheet = Tag(L::kBed, id, Fabric()), pillow = Tag(L::kBed, id, Fabric());
    LocalBox(p.world_from_local, Vector3d(0, 0, 0.15), Vector3d(ws / 2, ds / 2, 0.15), frame);
    LocalBox(p.world_from_local, Vector3d(0.03, 0, 0.3 + (h - 0.3) / 2), Vector3d(ws / 2 - 0.05, ds / 2 - 0.03, (h - 0.3) / 2), sheet);
    LocalBox(p.world_from_local, Vector3d(-ws / 2 + 0.03, 0, 0.5), Vector3d(0.03, ds / 2, 0.5), frame);
    LocalBox(p.world_from_local, Vector3d(-ws / 2 + 0.3, 0, h + 0.06), Vector3d(0.2, ds * 0.35, 0.06), pillow);
  }

  void Sofa() {
    const double w = rng_.Uniform(1.7, 2.2), d = rng_.Uniform(0.8, 0.95);
    Placement p;
    const double s = PlaceScaled(w, d, 0.9, 0.03, true, &p);
    if (s == 0) return;
    const double ws = w * s, ds = d * s;
    const uint32_t id = AddObject(&scene_, L::kSofa, "sofa");
    SetYaw(id, p.world_from_local);
    const FaceTag body = Tag(L::kSofa, id, Fabric());
    Material cm = scene_.materials[body.material];
    cm.base = Jitter(rng_, cm.base, 0.04);
    const FaceTag cushion = Tag(L::kSofa, id, cm);
    LocalBox(p.world_from_local, Vector3d(0, 0, 0.2), Vector3d(ws / 2, ds / 2, 0.2), body);
    LocalBox(p.world_from_local, Vector3d(0, -ds / 2 + 0.1, 0.6), Vector3d(ws / 2, 0.1, 0.25), body);
    LocalBox(p.world_from_local, Vector3d(-ws / 2 + 0.09, 0.05, 0.52), Vector3d(0.09, ds / 2 - 0.05, 0.12), body);
    LocalBox(p.world_from_local, Vector3d(ws / 2 - 0.09, 0.05, 0.52), Vector3d(0.09, ds / 2 - 0.05, 0.12), body);
    const double cw = (ws - 0.36) / 2;
    for (int i = 0; i < 2; ++i)
      LocalBox(p.world_from_local, Vector3d(-ws / 2 + 0.18 + cw * (i + 0.5), 0.08, 0.46), Vector3d(cw / 2 - 0.01, ds / 2 - 0.2, 0.06), cushion);
  }

  void Bottle(const Vector3d& base, uint32_t& count) {
    const uint32_t id = AddObject(&scene_, L::kBottle, "bottle");
    const FaceTag t = Tag(L::kBottle, id, Mat(Pattern::kMetal, Jitter(rng_, Pick(rng_, {{0.2f, 0.5f, 0.25f}, {0.5f, 0.3f, 0.15f}, {0.7f, 0.75f, 0.8f}}), 0.08), {0.9f, 0.9f, 0.9f}, ts_ * 0.5, 0.4));
    const double r = rng_.Uniform(0.03, 0.045), h = rng_.Uniform(0.18, 0.28);
    AddCylinder(&scene_, base, r, r, h * 0.7, 10, t);
    AddCylinder(&scene_, base + Vector3d(0, 0, h * 0.7), r, r * 0.35, h * 0.3, 10, t);
    ++count;
  }

  void Shelf() {
    const double w = rng_.Uniform(0.8, 1.1), d = 0.35, h = rng_.Uniform(1.6, 2.0);
    Placement p;
    const double s = PlaceScaled(w, d, h, 0.01, true, &p);
    if (s == 0) return;
    const double ws = w * s;
    const uint32_t id = AddObject(&scene_, L::kShelf, "shelf");
    SetYaw(id, p.world_from_local);
    const FaceTag t = Tag(L::kShelf, id, Wood());
    const double th = 0.02;
    LocalBox(p.world_from_local, Vector3d(-ws / 2 + th, 0, h / 2), Vector3d(th, d / 2, h / 2), t);
    LocalBox(p.world_from_local, Vector3d(ws / 2 - th, 0, h / 2), Vector3d(th, d / 2, h / 2), t);
    LocalBox(p.world_from_local, Vector3d(0, -d / 2 + 0.01, h / 2), Vector3d(ws / 2 - 2 * th, 0.01, h / 2), t);
    const int boards = 4;
    uint32_t bottles = 0;
    for (int b = 0; b <= boards; ++b) {
      const double z = 0.05 + (h - 0.07) * b / boards;
      LocalBox(p.world_from_local, Vector3d(0, 0.01, z), Vector3d(ws / 2 - 2 * th, d / 2 - 0.01, th / 2), t);
      if (b == boards) break;
      // Books (other objects) and bottles on the board.
      double x = -ws / 2 + 2 * th + 0.02;
      while (x < ws / 2 - 0.12) {
        if (rng_.Bernoulli(0.3)) {
          const Vector3d base = p.world_from_local * Vector3d(x + 0.05, 0.02, z + th / 2);
          Bottle(base, bottles);
          x += 0.11;
        } else {
          const uint32_t bid = AddObject(&scene_, L::kOtherObject, "books");
          SetYaw(bid, p.world_from_local);
          const FaceTag bt = Tag(L::kOtherObject, bid, Mat(Pattern::kFabric, Jitter(rng_, Pick(rng_, kFabrics), 0.15), {0.9f, 0.9f, 0.85f}, ts_ * 0.5, 0.5));
          const int n = rng_.UniformInt(3, 7);
          for (int i = 0; i < n && x < ws / 2 - 0.06; ++i) {
            const double bw = rng_.Uniform(0.02, 0.045), bh = rng_.Uniform(0.15, std::min(0.3, (h - 0.07) / boards - 0.04));
            LocalBox(p.world_from_local, Vector3d(x + bw / 2, 0.02, z + th / 2 + bh / 2), Vector3d(bw / 2 - 0.002, rng_.Uniform(0.09, 0.13), bh / 2), bt);
            x += bw;
          }
          x += 0.03;
        }
      }
    }
  }

  void Monitor(const Rigid3d& pose_on_surface, double width, uint16_t label) {
    const uint32_t id = AddObject(&scene_, label, "tv_monitor");
    SetYaw(id, pose_on_surface);
    const FaceTag body = Tag(label, id, Mat(Pattern::kMetal, Jitter(rng_, {0.12f, 0.12f, 0.13f}, 0.03), {0.3f, 0.3f, 0.3f}, ts_, 0.3));
    const FaceTag screen = Tag(label, id, Mat(Pattern::kScreen, Jitter(rng_, {0.05f, 0.05f, 0.08f}, 0.03), {0.5f, 0.5f, 0.5f}, ts_ * 0.75, 0.5));
    const double h = width * 0.58;
    LocalBox(pose_on_surface, Vector3d(0, 0, 0.01), Vector3d(0.12, 0.08, 0.01), body);
    LocalBox(pose_on_surface, Vector3d(0, -0.02, 0.06), Vector3d(0.025, 0.015, 0.06), body);
    LocalBox(pose_on_surface, Vector3d(0, 0, 0.12 + h / 2), Vector3d(width / 2, 0.025, h / 2), body);
    // Screen face just in front of the body (front = +y).
    const Vector3d a = pose_on_surface * Vector3d(-width / 2 + 0.02, 0.0255, 0.14);
    const Vector3d b = pose_on_surface * Vector3d(width / 2 - 0.02, 0.0255, 0.14);
    const Vector3d c = pose_on_surface * Vector3d(width / 2 - 0.02, 0.0255, 0.1 + h);
    const Vector3d e = pose_on_surface * Vector3d(-width / 2 + 0.02, 0.0255, 0.1 + h);
    AddQuad(&scene_, a, b, c, e, screen);
  }

  void Cabinet() {
    const double w = rng_.Uniform(0.9, 1.3), d = rng_.Uniform(0.4, 0.5), h = rng_.Uniform(0.6, 0.85);
    Placement p;
    const double s = PlaceScaled(w, d, h + 0.7, 0.02, true, &p);
    if (s == 0) return;
    const double ws = w * s;
    const uint32_t id = AddObject(&scene_, L::kCabinet, "cabinet");
    SetYaw(id, p.world_from_local);
    const FaceTag t = Tag(L::kCabinet, id, Wood());
    const FaceTag handle = Tag(L::kCabinet, id, Mat(Pattern::kMetal, {0.75f, 0.75f, 0.78f}, {0.4f, 0.4f, 0.4f}, ts_, 0.2));
    LocalBox(p.world_from_local, Vector3d(0, 0, h / 2), Vector3d(ws / 2, d / 2, h / 2), t);
    LocalBox(p.world_from_local, Vector3d(-0.05, d / 2 + 0.01, h * 0.7), Vector3d(0.01, 0.01, 0.06), handle);
    LocalBox(p.world_from_local, Vector3d(0.05, d / 2 + 0.01, h * 0.7), Vector3d(0.01, 0.01, 0.06), handle);
    // TV on top.
    Monitor(p.world_from_local * Rigid3d(Eigen::Quaterniond::Identity(), Vector3d(0, 0, h)), std::min(ws * 0.9, 1.0), L::kTvMonitor);
  }

  void Chair(const Rigid3d& pose, const FaceTag& t, const FaceTag& seat) {
    const double sw = 0.44, sd = 0.44, sh = 0.45;
    for (int i = 0; i < 4; ++i)
      LocalBox(pose, Vector3d((i & 1 ? 1 : -1) * (sw / 2 - 0.03), (i & 2 ? 1 : -1) * (sd / 2 - 0.03), sh / 2), Vector3d(0.02, 0.02, sh / 2), t);
    LocalBox(pose, Vector3d(0, 0, sh + 0.025), Vector3d(sw / 2, sd / 2, 0.025), seat);
    LocalBox(pose, Vector3d(0, -sd / 2 + 0.02, sh + 0.45), Vector3d(sw / 2, 0.02, 0.2), t);
  }

  void TableGroup() {
    const double tw = rng_.Uniform(1.0, 1.3), td = rng_.Uniform(0.65, 0.8), th = 0.75;
    const double cw = 0.5;
    const double gw = tw + 2 * cw, gd = td + cw;
    Placement p;
    const double s = PlaceScaled(gw, gd, 1.2, 0.08, true, &p);
    if (s == 0) return;
    // Group frame: table against the wall side, chairs at both ends and in front.
    const double tws = tw * s, tds = td * s;
    const Rigid3d table_pose = p.world_from_local * Rigid3d(Eigen::Quaterniond::Identity(), Vector3d(0, -gd * s / 2 + tds / 2, 0));
    const uint32_t id = AddObject(&scene_, L::kTable, "table");
    SetYaw(id, table_pose);
    const FaceTag t = Tag(L::kTable, id, Wood());
    LocalBox(table_pose, Vector3d(0, 0, th - 0.02), Vector3d(tws / 2, tds / 2, 0.02), t);
    for (int i = 0; i < 4; ++i)
      LocalBox(table_pose, Vector3d((i & 1 ? 1 : -1) * (tws / 2 - 0.05), (i & 2 ? 1 : -1) * (tds / 2 - 0.05), (th - 0.04) / 2), Vector3d(0.025, 0.025, (th - 0.04) / 2), t);
    // Monitor or a plant and a bottle on the table.
    const Rigid3d top = table_pose * Rigid3d(Eigen::Quaterniond::Identity(), Vector3d(rng_.Uniform(-0.15, 0.15) * tws, -tds * 0.2, th));
    Monitor(top, 0.5, L::kTvMonitor);
    uint32_t nb = 0;
    Bottle(table_pose * Vector3d(tws * 0.35, tds * 0.2, th), nb);
    const Material chair_m = Wood();
    const Material seat_m = Fabric();
    const double chair_offsets[3][3] = {{-tws / 2 - 0.22, 0, -M_PI / 2}, {tws / 2 + 0.22, 0, M_PI / 2}, {0, tds / 2 + 0.25, M_PI}};
    for (int i = 0; i < 3; ++i) {
      if (i == 2 && rng_.Bernoulli(0.3)) continue;
      const uint32_t cid = AddObject(&scene_, L::kChair, "chair");
      const FaceTag ct = Tag(L::kChair, cid, chair_m), st = Tag(L::kChair, cid, seat_m);
      const Rigid3d cp = table_pose * Rigid3d(Eigen::Quaterniond(Eigen::AngleAxisd(chair_offsets[i][2] + rng_.Uniform(-0.2, 0.2), Vector3d::UnitZ())),
                                              Vector3d(chair_offsets[i][0], chair_offsets[i][1], 0));
      SetYaw(cid, cp);
      Chair(cp, ct, st);
    }
  }

  void Plant() {
    Placement p;
    const double size = rng_.Uniform(0.4, 0.6);
    const double h = rng_.Uniform(0.8, 1.4);
    const double s = PlaceScaled(size, size, h, 0.05, rng_.Bernoulli(0.7), &p);
    if (s == 0) return;
    const uint32_t id = AddObject(&scene_, L::kPlant, "plant");
    SetYaw(id, p.world_from_local);
    const FaceTag pot = Tag(L::kPlant, id, Mat(Pattern::kPlaster, Jitter(rng_, {0.6f, 0.35f, 0.25f}, 0.06), {0.3f, 0.2f, 0.1f}, ts_, 0.35));
    const FaceTag leaves = Tag(L::kPlant, id, Mat(Pattern::kFoliage, Jitter(rng_, {0.2f, 0.5f, 0.2f}, 0.06), {0.1f, 0.3f, 0.08f}, ts_ * 0.75, 0.5));
    const Vector3d base = p.world_from_local.translation;
    const double r = size * s * 0.3;
    AddCylinder(&scene_, base, r * 0.8, r, 0.35 * s, 12, pot);
    AddCylinder(&scene_, base + Vector3d(0, 0, 0.3 * s), 0.015, 0.015, h * 0.5, 5, leaves);
    const int blobs = rng_.UniformInt(3, 5);
    for (int i = 0; i < blobs; ++i) {
      const Vector3d c = base + Vector3d(rng_.Uniform(-0.6, 0.6) * r, rng_.Uniform(-0.6, 0.6) * r, h * rng_.Uniform(0.55, 0.95));
      const double rr = size * s * rng_.Uniform(0.22, 0.35);
      AddEllipsoid(&scene_, c, Vector3d(rr, rr, rr * rng_.Uniform(0.7, 1.1)), 6, 10, leaves);
    }
  }

  void Person() {
    const double height = rng_.Uniform(1.6, 1.85);
    Placement p;
    const double s = PlaceScaled(0.55, 0.35, height, 0.3, rng_.Bernoulli(0.5), &p);
    if (s == 0) return;
    const uint32_t id = AddObject(&scene_, L::kPerson, "person");
    SetYaw(id, p.world_from_local);
    const FaceTag legs = Tag(L::kPerson, id, Mat(Pattern::kFabric, Jitter(rng_, Pick(rng_, {{0.15f, 0.2f, 0.4f}, {0.2f, 0.2f, 0.2f}, {0.5f, 0.45f, 0.35f}}), 0.05), {0.1f, 0.1f, 0.1f}, ts_ * 0.5, 0.45));
    const FaceTag shirt = Tag(L::kPerson, id, Fabric());
    const FaceTag skin = Tag(L::kPerson, id, Mat(Pattern::kFabric, Jitter(rng_, Pick(rng_, {{0.85f, 0.68f, 0.55f}, {0.6f, 0.42f, 0.3f}, {0.4f, 0.28f, 0.2f}}), 0.03), {0.3f, 0.2f, 0.15f}, ts_ * 0.5, 0.25));
    const double k = height / 1.75;
    const Rigid3d& P = p.world_from_local;
    LocalBox(P, Vector3d(-0.1 * k, 0, 0.43 * k), Vector3d(0.075 * k, 0.09 * k, 0.43 * k), legs);
    LocalBox(P, Vector3d(0.1 * k, 0, 0.43 * k), Vector3d(0.075 * k, 0.09 * k, 0.43 * k), legs);
    LocalBox(P, Vector3d(0, 0, 1.14 * k), Vector3d(0.2 * k, 0.11 * k, 0.28 * k), shirt);
    LocalBox(P, Vector3d(-0.26 * k, 0, 1.1 * k), Vector3d(0.05 * k, 0.06 * k, 0.3 * k), shirt);
    LocalBox(P, Vector3d(0.26 * k, 0, 1.1 * k), Vector3d(0.05 * k, 0.06 * k, 0.3 * k), shirt);
    AddEllipsoid(&scene_, P * Vector3d(0, 0, 1.54 * k), Vector3d(0.1 * k, 0.1 * k, 0.12 * k), 8, 12, skin);
  }

  void Picture() {
    for (int attempt = 0; attempt < 50; ++attempt) {
      const int w = rng_.UniformInt(0, 3);
      const double pw = rng_.Uniform(0.4, 0.9), ph = rng_.Uniform(0.3, 0.7);
      const double u = rng_.Uniform(pw / 2 + 0.1, walls_[w].length - pw / 2 - 0.1), z = rng_.Uniform(1.3, std::min(1.9, H_ - ph / 2 - 0.15));
      bool ok = true;
      for (const auto& op : openings_)
        if (op.wall == w && u - pw / 2 < op.u1 + 0.1 && op.u0 - 0.1 < u + pw / 2 && z - ph / 2 < op.z1 + 0.1) ok = false;
      for (const auto& pic : pictures_)
        if (pic.first == w && std::abs(pic.second - u) < pw + 0.2) ok = false;
      // Not above tall furniture.
      const Vector3d at = WallPoint(w, u, 0) + 0.1 * walls_[w].inward;
      for (size_t i = 0; i < occupied_.size(); ++i)
        if (tall_[i] && at.x() > occupied_[i].min.x() - pw && at.x() < occupied_[i].max.x() + pw &&
            at.y() > occupied_[i].min.y() - pw && at.y() < occupied_[i].max.y() + pw)
          ok = false;
      if (!ok) continue;
      pictures_.push_back({w, u});
      const uint32_t id = AddObject(&scene_, L::kPicture, "picture");
      SetYaw(id, walls_[w].yaw);
      const FaceTag frame = Tag(L::kPicture, id, Wood());
      const FaceTag art = Tag(L::kPicture, id, Mat(Pattern::kScreen, Jitter(rng_, {0.3f, 0.25f, 0.2f}, 0.1), {0.5f, 0.5f, 0.5f}, ts_ * 1.5, 0.6));
      const Rigid3d pose(Eigen::Quaterniond(Eigen::AngleAxisd(walls_[w].yaw, Vector3d::UnitZ())), WallPoint(w, u, z) + 0.015 * walls_[w].inward);
      AddBox(&scene_, pose, Vector3d(pw / 2, 0.015, ph / 2), frame);
      const Vector3d a = pose * Vector3d(-pw / 2 + 0.04, 0.0152, -ph / 2 + 0.04), b = pose * Vector3d(pw / 2 - 0.04, 0.0152, -ph / 2 + 0.04);
      const Vector3d c = pose * Vector3d(pw / 2 - 0.04, 0.0152, ph / 2 - 0.04), d = pose * Vector3d(-pw / 2 + 0.04, 0.0152, ph / 2 - 0.04);
      AddQuad(&scene_, a, b, c, d, art);
      return;
    }
  }

  void Box() {
    Placement p;
    const double w = rng_.Uniform(0.3, 0.6), d = rng_.Uniform(0.3, 0.5), h = rng_.Uniform(0.25, 0.5);
    if (PlaceScaled(w, d, h, 0.05, false, &p) == 0) return;
    const uint32_t id = AddObject(&scene_, L::kOtherObject, "box");
    SetYaw(id, p.world_from_local);
    const FaceTag t = Tag(L::kOtherObject, id, Mat(Pattern::kFabric, Jitter(rng_, {0.65f, 0.5f, 0.35f}, 0.08), {0.3f, 0.25f, 0.15f}, ts_, 0.45));
    LocalBox(p.world_from_local, Vector3d(0, 0, h / 2), Vector3d(w / 2, d / 2, h / 2), t);
  }

  void MarkTall(size_t before) {
    while (tall_.size() < occupied_.size()) tall_.push_back(occupied_.size() > before);
  }

  void PlaceFurniture() {
    // Required classes first (largest first), then extras.
    size_t n = occupied_.size();
    Bed(); MarkTall(n);
    n = occupied_.size(); Sofa(); MarkTall(n);
    n = occupied_.size(); Shelf(); MarkTall(n);
    n = occupied_.size(); Cabinet(); MarkTall(n);
    n = occupied_.size(); TableGroup(); MarkTall(n);
    n = occupied_.size(); Plant(); MarkTall(n);
    n = occupied_.size(); Person(); MarkTall(n);
    for (int i = 0; i < o_.extra_objects; ++i) {
      n = occupied_.size();
      switch (i % 4) {
        case 0: Picture(); break;
        case 1: Plant(); break;
        case 2: Picture(); break;
        default: Box(); break;
      }
      MarkTall(n);
    }
    Picture();
  }

  const IndoorSceneOptions& o_;
  Rng rng_;
  uint64_t seed_;
  Scene scene_;
  double W_ = 0, D_ = 0, H_ = 0, ts_ = 0.02;
  std::vector<Wall> walls_;
  std::vector<Opening> openings_;
  Footprint free_, door_zone_{Vector2d(-1, -1), Vector2d(-1, -1)};
  std::vector<std::pair<Footprint, double>> window_zones_;
  std::vector<Footprint> occupied_;
  std::vector<bool> tall_;
  std::vector<std::pair<int, double>> pictures_;
  std::vector<uint32_t> wall_instances_;
  std::vector<FaceTag> wall_tags_;
  Material wall_mat_;
  bool wall_color_set_ = false;
};

}  // namespace

Status IndoorSceneOptions::Check() const {
  if (!(min_room_size_m >= 3.0 && max_room_size_m >= min_room_size_m && max_room_size_m <= 50))
    return InvalidArgument("room size range must satisfy 3 <= min <= max <= 50 m");
  if (!(min_height_m >= 2.2 && max_height_m >= min_height_m && max_height_m <= 10))
    return InvalidArgument("room height range must satisfy 2.2 <= min <= max <= 10 m");
  if (!(furniture_ring_m > 0.5)) return InvalidArgument("furniture_ring_m must be > 0.5 m");
  if (windows < 1 || windows > 3) return InvalidArgument("windows must be in [1, 3]");
  if (extra_objects < 0 || extra_objects > 100) return InvalidArgument("extra_objects must be in [0, 100]");
  if (!(texture_scale_m >= 0.002 && texture_scale_m <= 0.5)) return InvalidArgument("texture_scale_m must be in [0.002, 0.5]");
  return Status::Ok();
}

Expected<Scene> BuildIndoorScene(const IndoorSceneOptions& options, uint64_t seed) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  IndoorBuilder builder(options, internal::HashCombine(seed, 0x1D00Full));
  return builder.Build();
}

}  // namespace semslam::synth
