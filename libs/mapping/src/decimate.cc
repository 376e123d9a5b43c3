// Label-preserving quadric decimation with OpenMesh (see decimate.h).
#include "semslam/mapping/decimate.h"

#include <cmath>
#include <numeric>
#include <vector>

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModAspectRatioT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>
#include <fmt/format.h>

namespace semslam::mapping {
namespace {

using DecimateOmMesh = OpenMesh::TriMesh_ArrayKernelT<>;

// With keep_mesh_border off: a vertex on the mesh border may only collapse along a border edge
// into its border neighbour, and only where the border turns by at most max_turn_deg there (the
// border point moves onto the chord of its two border neighbours), so straight scan edges thin
// out while corners and curved holes keep their shape. Binary: legal or illegal, no priority.
template <typename MeshT>
class DecimateModBorderT : public OpenMesh::Decimater::ModBaseT<MeshT> {
 public:
  DECIMATING_MODULE(DecimateModBorderT, MeshT, Border);
  explicit DecimateModBorderT(MeshT& mesh) : Base(mesh, true) {}
  void set_max_turn_deg(double deg) { min_cos_ = std::cos(deg * 3.14159265358979323846 / 180.0); }

  float collapse_priority(const CollapseInfo& ci) override {
    const Mesh& m = Base::mesh();
    if (!m.is_boundary(ci.v0)) return float(Base::LEGAL_COLLAPSE);
    if (!m.is_boundary(m.edge_handle(ci.v0v1))) return float(Base::ILLEGAL_COLLAPSE);
    // The border neighbour of v0 other than v1 (a vertex on two border loops is left alone).
    typename Mesh::VertexHandle other;
    int border_neighbours = 0;
    for (auto it = m.cvoh_iter(ci.v0); it.is_valid(); ++it) {
      if (!m.is_boundary(m.edge_handle(*it))) continue;
      ++border_neighbours;
      if (m.to_vertex_handle(*it) != ci.v1) other = m.to_vertex_handle(*it);
    }
    if (border_neighbours != 2 || !other.is_valid()) return float(Base::ILLEGAL_COLLAPSE);
    const auto in = (ci.p0 - m.point(other)).normalized(), out = (ci.p1 - ci.p0).normalized();
    return float(OpenMesh::dot(in, out) >= min_cos_ ? Base::LEGAL_COLLAPSE : Base::ILLEGAL_COLLAPSE);
  }

 private:
  double min_cos_ = std::cos(15.0 * 3.14159265358979323846 / 180.0);
};

uint32_t DecimateFindRoot(std::vector<uint32_t>& parent, uint32_t v) {
  while (parent[v] != v) {
    parent[v] = parent[parent[v]];
    v = parent[v];
  }
  return v;
}

// Copies the vertices `keep_vertex` marks and the faces `keep_face` marks (re-indexed).
Mesh DecimateSubset(const Mesh& mesh, const std::vector<char>& keep_vertex, const std::vector<char>& keep_face) {
  Mesh out;
  std::vector<uint32_t> new_index(mesh.num_vertices(), UINT32_MAX);
  for (size_t v = 0; v < mesh.num_vertices(); ++v) {
    if (!keep_vertex[v]) continue;
    new_index[v] = static_cast<uint32_t>(out.vertices.size());
    out.vertices.push_back(mesh.vertices[v]);
    if (mesh.has_normals()) out.normals.push_back(mesh.normals[v]);
    if (mesh.has_colors()) out.colors.push_back(mesh.colors[v]);
    if (mesh.has_labels()) out.labels.push_back(mesh.labels[v]);
    if (mesh.has_instances()) out.instances.push_back(mesh.instances[v]);
    if (mesh.has_confidences()) out.confidences.push_back(mesh.confidences[v]);
  }
  for (size_t f = 0; f < mesh.num_faces(); ++f) {
    if (!keep_face[f]) continue;
    const auto& t = mesh.faces[f];
    out.faces.push_back({new_index[t[0]], new_index[t[1]], new_index[t[2]]});
    if (mesh.has_face_labels()) out.face_labels.push_back(mesh.face_labels[f]);
  }
  return out;
}

bool DecimateSameRegion(const Mesh& mesh, uint32_t a, uint32_t b) {
  if (mesh.has_labels() && mesh.labels[a] != mesh.labels[b]) return false;
  if (mesh.has_instances() && mesh.instances[a] != mesh.instances[b]) return false;
  return true;
}

// Builds the OpenMesh mesh; faces OpenMesh rejects (non-manifold) are reported in *skipped.
// Vertex property "orig" holds the input index, face property "orig" the input face.
void DecimateBuild(const Mesh& mesh, DecimateOmMesh* om, OpenMesh::VPropHandleT<uint32_t> vorig,
                   OpenMesh::FPropHandleT<uint32_t> forig, std::vector<uint32_t>* skipped) {
  std::vector<DecimateOmMesh::VertexHandle> handles(mesh.num_vertices());
  for (size_t v = 0; v < mesh.num_vertices(); ++v) {
    const Eigen::Vector3f& p = mesh.vertices[v];
    handles[v] = om->add_vertex(DecimateOmMesh::Point(p.x(), p.y(), p.z()));
    om->property(vorig, handles[v]) = static_cast<uint32_t>(v);
  }
  for (size_t f = 0; f < mesh.num_faces(); ++f) {
    const auto& t = mesh.faces[f];
    const auto fh = om->add_face(handles[t[0]], handles[t[1]], handles[t[2]]);
    if (!fh.is_valid()) {
      skipped->push_back(static_cast<uint32_t>(f));
      continue;
    }
    om->property(forig, fh) = static_cast<uint32_t>(f);
  }
}

// Locks every vertex whose removal could move a label/instance/face-label boundary (with
// keep_labels) or the mesh border (with keep_border); returns how many.
size_t DecimateLockBoundaries(const Mesh& mesh, bool keep_border, bool keep_labels, DecimateOmMesh* om,
                              OpenMesh::VPropHandleT<uint32_t> vorig, OpenMesh::FPropHandleT<uint32_t> forig) {
  size_t locked = 0;
  for (const auto vh : om->vertices()) {
    const uint32_t v = om->property(vorig, vh);
    bool lock = keep_border && om->is_boundary(vh);
    for (auto it = om->cvv_iter(vh); keep_labels && !lock && it.is_valid(); ++it)
      lock = !DecimateSameRegion(mesh, v, om->property(vorig, *it));
    if (keep_labels && !lock && mesh.has_face_labels()) {
      int first = -1;
      for (auto it = om->cvf_iter(vh); !lock && it.is_valid(); ++it) {
        const int label = mesh.face_labels[om->property(forig, *it)];
        if (first < 0) first = label;
        lock = label != first;
      }
    }
    if (lock) {
      om->status(vh).set_locked(true);
      ++locked;
    }
  }
  return locked;
}

}  // namespace

Status DecimateOptions::Check() const {
  if (!(max_error_m >= 0.0) || !std::isfinite(max_error_m))
    return InvalidArgument(fmt::format("decimate: max_error_m must be >= 0 (0 = no limit), got {}", max_error_m));
  if (!(max_normal_deviation_deg > 0.0 && max_normal_deviation_deg <= 180.0))
    return InvalidArgument(
        fmt::format("decimate: max_normal_deviation_deg must be in (0, 180], got {}", max_normal_deviation_deg));
  if (!(max_aspect_ratio == 0.0 || max_aspect_ratio >= 1.0) || !std::isfinite(max_aspect_ratio))
    return InvalidArgument(fmt::format("decimate: max_aspect_ratio must be 0 (no limit) or >= 1, got {}", max_aspect_ratio));
  if (!(max_border_turn_deg >= 0.0 && max_border_turn_deg <= 180.0))
    return InvalidArgument(fmt::format("decimate: max_border_turn_deg must be in [0, 180], got {}", max_border_turn_deg));
  return Status::Ok();
}

Mesh RemoveSmallComponents(const Mesh& mesh, size_t min_faces, size_t* removed_components) {
  std::vector<uint32_t> parent(mesh.num_vertices());
  std::iota(parent.begin(), parent.end(), 0u);
  for (const auto& t : mesh.faces)
    for (int k = 1; k < 3; ++k) {
      const uint32_t a = DecimateFindRoot(parent, t[0]), b = DecimateFindRoot(parent, t[k]);
      if (a != b) parent[a] = b;
    }
  std::vector<size_t> faces_of_root(mesh.num_vertices(), 0);
  for (const auto& t : mesh.faces) ++faces_of_root[DecimateFindRoot(parent, t[0])];
  size_t removed = 0;
  for (size_t v = 0; v < mesh.num_vertices(); ++v)
    if (parent[v] == v && faces_of_root[v] > 0 && faces_of_root[v] < min_faces) ++removed;
  if (removed_components != nullptr) *removed_components = removed;
  std::vector<char> keep_face(mesh.num_faces()), keep_vertex(mesh.num_vertices(), 0);
  for (size_t f = 0; f < mesh.num_faces(); ++f) {
    const auto& t = mesh.faces[f];
    keep_face[f] = faces_of_root[DecimateFindRoot(parent, t[0])] >= min_faces;
    if (keep_face[f]) keep_vertex[t[0]] = keep_vertex[t[1]] = keep_vertex[t[2]] = 1;
  }
  return DecimateSubset(mesh, keep_vertex, keep_face);
}

Expected<Mesh> DecimateMesh(const Mesh& input, const DecimateOptions& options, DecimateSummary* summary) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  SEMSLAM_RETURN_IF_ERROR(input.Validate());
  DecimateSummary local;
  DecimateSummary& s = summary != nullptr ? *summary : local;
  s = {};
  s.input_faces = input.num_faces();
  s.input_vertices = input.num_vertices();
  const Mesh mesh = RemoveSmallComponents(input, options.min_component_faces, &s.removed_components);
  s.removed_component_faces = input.num_faces() - mesh.num_faces();

  DecimateOmMesh om;
  OpenMesh::VPropHandleT<uint32_t> vorig;
  OpenMesh::FPropHandleT<uint32_t> forig;
  om.add_property(vorig);
  om.add_property(forig);
  std::vector<uint32_t> skipped;  // non-manifold faces: kept as they are
  {
    // OpenMesh prints "PolyMeshT::add_face: complex edge" for every face it rejects; those faces
    // are handled here (kept unchanged, counted in the summary), so its lines are silenced while
    // the mesh is built and its stream restored after.
    const bool was_enabled = ::omerr().is_enabled();
    ::omerr().disable();
    DecimateBuild(mesh, &om, vorig, forig, &skipped);
    if (was_enabled) ::omerr().enable();
  }
  s.non_manifold_faces = skipped.size();
  om.request_vertex_status();
  om.request_edge_status();
  om.request_face_status();
  om.request_face_normals();
  om.update_face_normals();
  s.locked_vertices = DecimateLockBoundaries(mesh, options.keep_mesh_border, options.keep_label_boundaries, &om, vorig, forig);
  // Vertices of faces OpenMesh could not add stay too (their faces are copied unchanged).
  for (const uint32_t f : skipped)
    for (const uint32_t v : mesh.faces[f]) om.status(om.vertex_handle(v)).set_locked(true);

  if (options.target_faces > 0 && om.n_faces() + skipped.size() > options.target_faces) {
    OpenMesh::Decimater::DecimaterT<DecimateOmMesh> decimater(om);
    OpenMesh::Decimater::ModQuadricT<DecimateOmMesh>::Handle quadric;
    OpenMesh::Decimater::ModNormalFlippingT<DecimateOmMesh>::Handle flipping;
    DecimateModBorderT<DecimateOmMesh>::Handle border;
    OpenMesh::Decimater::ModAspectRatioT<DecimateOmMesh>::Handle aspect;
    decimater.add(quadric);
    decimater.add(flipping);
    if (options.max_aspect_ratio > 0.0) {
      decimater.add(aspect);
      decimater.module(aspect).set_binary(true);
      decimater.module(aspect).set_aspect_ratio(static_cast<float>(options.max_aspect_ratio));
    }
    if (!options.keep_mesh_border) {
      decimater.add(border);
      decimater.module(border).set_max_turn_deg(options.max_border_turn_deg);
    }
    if (options.max_error_m > 0.0) decimater.module(quadric).set_max_err(options.max_error_m * options.max_error_m);
    else decimater.module(quadric).unset_max_err();
    decimater.module(flipping).set_max_normal_deviation(options.max_normal_deviation_deg);
    if (!decimater.initialize()) return AlgorithmFailed("decimate: OpenMesh decimater did not initialize");
    const size_t budget = options.target_faces > skipped.size() ? options.target_faces - skipped.size() : 0;
    decimater.decimate_to_faces(0, budget);
    om.garbage_collection();
  }

  std::vector<char> keep_vertex(mesh.num_vertices(), 0), keep_face(mesh.num_faces(), 0);
  std::vector<std::array<uint32_t, 3>> faces;
  std::vector<uint32_t> face_source;
  for (const auto fh : om.faces()) {
    std::array<uint32_t, 3> t{};
    int k = 0;
    for (auto it = om.cfv_iter(fh); it.is_valid() && k < 3; ++it) t[k++] = om.property(vorig, *it);
    faces.push_back(t);
    face_source.push_back(om.property(forig, fh));
  }
  for (const uint32_t f : skipped) {
    faces.push_back(mesh.faces[f]);
    face_source.push_back(f);
  }
  for (const auto& t : faces) keep_vertex[t[0]] = keep_vertex[t[1]] = keep_vertex[t[2]] = 1;
  Mesh out = DecimateSubset(mesh, keep_vertex, keep_face);  // vertices only
  std::vector<uint32_t> new_index(mesh.num_vertices(), UINT32_MAX);
  for (size_t v = 0, n = 0; v < mesh.num_vertices(); ++v)
    if (keep_vertex[v]) new_index[v] = static_cast<uint32_t>(n++);
  for (size_t i = 0; i < faces.size(); ++i) {
    out.faces.push_back({new_index[faces[i][0]], new_index[faces[i][1]], new_index[faces[i][2]]});
    if (mesh.has_face_labels()) out.face_labels.push_back(mesh.face_labels[face_source[i]]);
  }
  if (out.has_normals()) {
    std::fill(out.normals.begin(), out.normals.end(), Eigen::Vector3f::Zero());
    for (const auto& t : out.faces) {
      const Eigen::Vector3f n =
          (out.vertices[t[1]] - out.vertices[t[0]]).cross(out.vertices[t[2]] - out.vertices[t[0]]);
      for (const uint32_t v : t) out.normals[v] += n;
    }
    for (auto& n : out.normals) n = n.norm() > 0.f ? Eigen::Vector3f(n.normalized()) : Eigen::Vector3f::UnitZ();
  }
  s.output_faces = out.num_faces();
  s.output_vertices = out.num_vertices();
  return out;
}

}  // namespace semslam::mapping
