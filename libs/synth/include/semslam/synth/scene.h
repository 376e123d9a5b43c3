// Procedural scenes as triangle meshes in double precision, with per-face class label,
// instance id and material. World frame: z up, gravity along -z, metres.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "semslam/core/box3.h"
#include "semslam/core/mesh.h"
#include "semslam/core/rigid3.h"

namespace semslam::synth {

// Procedural surface patterns (texture.h evaluates them at world points).
enum class Pattern : uint8_t {
  kPlaster,   // walls: fine blocks + speckle + smooth variation
  kTiles,     // floors: square tiles with grout lines and per-tile tone
  kWood,      // planks with grain
  kFabric,    // fine weave + blotches
  kPanels,    // ceiling panels with grid lines
  kScreen,    // TV / monitor: blocky coloured "picture"
  kFoliage,   // plants
  kMetal,     // brushed, low contrast stripes
  kOutdoor,   // window view: sky gradient over a blocky skyline
  kGrass,     // terrain ground
  kRoof,      // terrain buildings (roofs and facades)
};

struct Material {
  std::array<float, 3> base{0.6f, 0.6f, 0.6f};    // RGB in [0, 1]
  std::array<float, 3> accent{0.3f, 0.3f, 0.3f};  // secondary colour (grout, grain, lines)
  Pattern pattern = Pattern::kPlaster;
  float scale_m = 0.02f;   // size of the finest texture cells in metres
  float contrast = 0.35f;  // relative brightness modulation
  uint32_t seed = 0;       // decorrelates materials sharing a pattern
};

// One semantic instance (a piece of furniture, a wall, the floor ...).
struct SceneObject {
  uint32_t instance = 0;  // 1-based, unique in the scene (0 = none)
  uint16_t label = 0;     // semslam::indoor class id
  std::string name;       // e.g. "chair"
  Eigen::AlignedBox3d bounds;
  // Yaw (radians about +z) of the object's own frame, as its builder placed it (0 for objects
  // built axis-aligned). UpdateBounds sets `box`: the gravity-aligned box of all its faces'
  // vertices in that frame (every part of a table or chair), centre and extents in the world.
  double yaw = 0;
  OrientedBox3 box;
};

struct Scene {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<uint32_t, 3>> faces;
  std::vector<uint16_t> face_labels;
  std::vector<uint32_t> face_instances;
  std::vector<uint32_t> face_materials;
  std::vector<Material> materials;
  std::vector<SceneObject> objects;  // objects[k].instance == k + 1
  // Direction towards the (fixed, view-independent) light, world frame, unit.
  Eigen::Vector3d light_dir_world = Eigen::Vector3d(0.3, 0.5, 0.81).normalized();
  float ambient = 0.55f;  // shade = ambient + (1 - ambient) * max(0, n . light)
  // Region the camera path may use (indoor: free of furniture; terrain: survey area).
  Eigen::AlignedBox3d free_space;
  Eigen::AlignedBox3d bounds;  // of all vertices
  std::string kind;            // "indoor" or "terrain"

  size_t num_faces() const { return faces.size(); }
  Eigen::Vector3d FaceNormal(size_t f) const;  // unit, by the right-hand rule on the face's vertex order
};

// Builders. Every primitive takes the material, label and instance of its faces.
uint32_t AddMaterial(Scene* scene, const Material& material);
// Creates a new instance of `label` and returns its id.
uint32_t AddObject(Scene* scene, uint16_t label, const std::string& name);

struct FaceTag {
  uint32_t material = 0;
  uint16_t label = 0;
  uint32_t instance = 0;
};

void AddTriangle(Scene* scene, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                 const FaceTag& tag);
// Quad a-b-c-d (planar, convex) as two triangles.
void AddQuad(Scene* scene, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
             const Eigen::Vector3d& d, const FaceTag& tag);
// Box with half extents `half` in its own frame, placed by world_from_box; outward normals.
void AddBox(Scene* scene, const Rigid3d& world_from_box, const Eigen::Vector3d& half, const FaceTag& tag);
// Axis-aligned box from min to max corners.
void AddAlignedBox(Scene* scene, const Eigen::Vector3d& min, const Eigen::Vector3d& max, const FaceTag& tag);
// Closed cylinder (prism with `segments` sides) of radius r from base centre up by height h along z.
void AddCylinder(Scene* scene, const Eigen::Vector3d& base_centre, double radius_bottom, double radius_top,
                 double height, int segments, const FaceTag& tag);
// Ellipsoid with semi-axes `radii` (axis-aligned) as a UV sphere.
void AddEllipsoid(Scene* scene, const Eigen::Vector3d& centre, const Eigen::Vector3d& radii, int rings,
                  int segments, const FaceTag& tag);

// Recomputes Scene::bounds and every object's bounds and oriented box from the faces.
void UpdateBounds(Scene* scene);

// Scene as a semslam Mesh (float vertices). Primitives never share vertices, so every vertex has
// one label, instance and colour (the material's base colour); face labels are set too.
Mesh SceneToMesh(const Scene& scene);

}  // namespace semslam::synth
