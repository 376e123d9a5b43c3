#include "semslam/synth/scene.h"

#include <algorithm>
#include <cmath>

namespace semslam::synth {

Eigen::Vector3d Scene::FaceNormal(size_t f) const {
  const auto& t = faces[f];
  const Eigen::Vector3d n = (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]);
  const double len = n.norm();
  return len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::UnitZ();
}

uint32_t AddMaterial(Scene* scene, const Material& material) {
  scene->materials.push_back(material);
  return static_cast<uint32_t>(scene->materials.size() - 1);
}

uint32_t AddObject(Scene* scene, uint16_t label, const std::string& name) {
  SceneObject o;
  o.instance = static_cast<uint32_t>(scene->objects.size() + 1);
  o.label = label;
  o.name = name;
  scene->objects.push_back(o);
  return o.instance;
}

namespace {

uint32_t AddVertex(Scene* scene, const Eigen::Vector3d& v) {
  scene->vertices.push_back(v);
  return static_cast<uint32_t>(scene->vertices.size() - 1);
}

void AddFace(Scene* scene, uint32_t a, uint32_t b, uint32_t c, const FaceTag& tag) {
  scene->faces.push_back({a, b, c});
  scene->face_labels.push_back(tag.label);
  scene->face_instances.push_back(tag.instance);
  scene->face_materials.push_back(tag.material);
}

}  // namespace

void AddTriangle(Scene* scene, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                 const FaceTag& tag) {
  const uint32_t ia = AddVertex(scene, a), ib = AddVertex(scene, b), ic = AddVertex(scene, c);
  AddFace(scene, ia, ib, ic, tag);
}

void AddQuad(Scene* scene, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
             const Eigen::Vector3d& d, const FaceTag& tag) {
  const uint32_t ia = AddVertex(scene, a), ib = AddVertex(scene, b), ic = AddVertex(scene, c),
                 id = AddVertex(scene, d);
  AddFace(scene, ia, ib, ic, tag);
  AddFace(scene, ia, ic, id, tag);
}

void AddBox(Scene* scene, const Rigid3d& world_from_box, const Eigen::Vector3d& half, const FaceTag& tag) {
  Eigen::Vector3d c[8];
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d local((i & 1) ? half.x() : -half.x(), (i & 2) ? half.y() : -half.y(),
                                (i & 4) ? half.z() : -half.z());
    c[i] = world_from_box * local;
  }
  // Counter-clockwise seen from outside.
  AddQuad(scene, c[0], c[2], c[3], c[1], tag);  // -z
  AddQuad(scene, c[4], c[5], c[7], c[6], tag);  // +z
  AddQuad(scene, c[0], c[1], c[5], c[4], tag);  // -y
  AddQuad(scene, c[2], c[6], c[7], c[3], tag);  // +y
  AddQuad(scene, c[0], c[4], c[6], c[2], tag);  // -x
  AddQuad(scene, c[1], c[3], c[7], c[5], tag);  // +x
}

void AddAlignedBox(Scene* scene, const Eigen::Vector3d& min, const Eigen::Vector3d& max, const FaceTag& tag) {
  AddBox(scene, Rigid3d(Eigen::Quaterniond::Identity(), 0.5 * (min + max)), 0.5 * (max - min), tag);
}

void AddCylinder(Scene* scene, const Eigen::Vector3d& base, double r0, double r1, double h, int segments,
                 const FaceTag& tag) {
  segments = std::max(segments, 3);
  const Eigen::Vector3d top = base + Eigen::Vector3d(0, 0, h);
  for (int i = 0; i < segments; ++i) {
    const double a0 = 2 * M_PI * i / segments, a1 = 2 * M_PI * (i + 1) / segments;
    const Eigen::Vector3d d0(std::cos(a0), std::sin(a0), 0), d1(std::cos(a1), std::sin(a1), 0);
    AddQuad(scene, base + r0 * d0, base + r0 * d1, top + r1 * d1, top + r1 * d0, tag);
    AddTriangle(scene, base, base + r0 * d1, base + r0 * d0, tag);
    if (r1 > 0) AddTriangle(scene, top, top + r1 * d0, top + r1 * d1, tag);
  }
}

void AddEllipsoid(Scene* scene, const Eigen::Vector3d& centre, const Eigen::Vector3d& radii, int rings,
                  int segments, const FaceTag& tag) {
  rings = std::max(rings, 2);
  segments = std::max(segments, 3);
  auto point = [&](int ring, int seg) {
    const double theta = M_PI * ring / rings;  // 0 at the top
    const double phi = 2 * M_PI * seg / segments;
    return Eigen::Vector3d(centre.x() + radii.x() * std::sin(theta) * std::cos(phi),
                           centre.y() + radii.y() * std::sin(theta) * std::sin(phi),
                           centre.z() + radii.z() * std::cos(theta));
  };
  for (int r = 0; r < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const Eigen::Vector3d a = point(r, s), b = point(r + 1, s), c = point(r + 1, s + 1), d = point(r, s + 1);
      if (r == 0) {
        AddTriangle(scene, a, b, c, tag);
      } else if (r == rings - 1) {
        AddTriangle(scene, a, b, d, tag);
      } else {
        AddQuad(scene, a, b, c, d, tag);
      }
    }
  }
}

void UpdateBounds(Scene* scene) {
  scene->bounds.setEmpty();
  // Per object: its vertices in its own yaw frame (local = Rz(-yaw) * world).
  std::vector<Eigen::AlignedBox3d> local(scene->objects.size());
  std::vector<Eigen::Matrix3d> local_from_world(scene->objects.size());
  for (size_t k = 0; k < scene->objects.size(); ++k) {
    scene->objects[k].bounds.setEmpty();
    local[k].setEmpty();
    local_from_world[k] = Eigen::AngleAxisd(-scene->objects[k].yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }
  for (size_t f = 0; f < scene->faces.size(); ++f) {
    const uint32_t inst = scene->face_instances[f];
    for (uint32_t v : scene->faces[f]) {
      scene->bounds.extend(scene->vertices[v]);
      if (inst < 1 || inst > scene->objects.size()) continue;
      scene->objects[inst - 1].bounds.extend(scene->vertices[v]);
      local[inst - 1].extend(local_from_world[inst - 1] * scene->vertices[v]);
    }
  }
  for (size_t k = 0; k < scene->objects.size(); ++k) {
    SceneObject& o = scene->objects[k];
    o.box = OrientedBox3{};
    o.box.yaw = o.yaw;
    if (local[k].isEmpty()) continue;
    o.box.center = local_from_world[k].transpose() * local[k].center();
    o.box.size = local[k].sizes();
  }
}

Mesh SceneToMesh(const Scene& scene) {
  Mesh mesh;
  const size_t nv = scene.vertices.size();
  mesh.vertices.resize(nv);
  mesh.colors.assign(nv, {0, 0, 0});
  mesh.labels.assign(nv, 0);
  mesh.instances.assign(nv, 0);
  for (size_t i = 0; i < nv; ++i) mesh.vertices[i] = scene.vertices[i].cast<float>();
  mesh.faces = scene.faces;
  mesh.face_labels = scene.face_labels;
  for (size_t f = 0; f < scene.faces.size(); ++f) {
    const Material& m = scene.materials[scene.face_materials[f]];
    const std::array<uint8_t, 3> rgb{static_cast<uint8_t>(std::clamp(m.base[0], 0.f, 1.f) * 255.f + 0.5f),
                                     static_cast<uint8_t>(std::clamp(m.base[1], 0.f, 1.f) * 255.f + 0.5f),
                                     static_cast<uint8_t>(std::clamp(m.base[2], 0.f, 1.f) * 255.f + 0.5f)};
    for (uint32_t v : scene.faces[f]) {
      mesh.colors[v] = rgb;
      mesh.labels[v] = scene.face_labels[f];
      mesh.instances[v] = scene.face_instances[f];
    }
  }
  return mesh;
}

}  // namespace semslam::synth
