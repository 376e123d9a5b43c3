// Label-preserving mesh decimation (OpenMesh quadric decimation; OpenMesh stays in decimate.cc).
// A collapse removes one vertex v0 into a neighbour v1. It is allowed only when every vertex of
// v0's one-ring has v0's label and instance and every face around v0 has one face label: so
// faces whose vertices carry different labels or instances (the label boundary) are never
// touched, a face of one class never gains a vertex of another, and the boundary stays where it
// was, vertex for vertex. Surviving vertices keep their position, colour, label, confidence and
// instance; surviving faces keep their face label. Components (connected by faces) with fewer
// than min_component_faces faces are removed first.
#pragma once

#include <cstddef>

#include "semslam/core/mesh.h"
#include "semslam/core/status.h"

namespace semslam::mapping {

struct DecimateOptions {
  // Triangle budget: collapse until at most this many faces remain, or no legal collapse is left
  // (then more remain). 0 = no decimation (only the component removal).
  size_t target_faces = 0;
  // Largest quadric error of a collapse, as a distance in metres (0 = no limit, only the budget).
  double max_error_m = 0.0;
  // Largest change of a face normal by a collapse, degrees (stops fold-overs), in (0, 180].
  double max_normal_deviation_deg = 60.0;
  // A collapse may not leave a face more elongated than this (OpenMesh's aspect ratio: longest
  // edge over the height on it: 1.15 for an equilateral triangle) unless it makes the faces rounder than they were;
  // 0 = no limit. Stops the slivers and fans of a deep reduction.
  double max_aspect_ratio = 0.0;
  // Vertices on an open border of the mesh (holes, the edge of a scan) are kept, so borders do
  // not erode (quadrics do not see them). Off: a border vertex may collapse along the border into
  // its border neighbour where the border turns by at most max_border_turn_deg there (straight
  // edges thin out, corners and curved holes stay).
  bool keep_mesh_border = true;
  double max_border_turn_deg = 15.0;
  // The label rule above (no collapse across a label, instance or face-label boundary). Off for a
  // coarse stand-in such as view_scene's moving-camera mesh, where faces may then mix labels (each
  // surviving vertex still keeps its own attributes); on for every mesh that is kept.
  bool keep_label_boundaries = true;
  // Components with fewer faces than this are dropped (0 or 1 = keep all).
  size_t min_component_faces = 0;

  Status Check() const;
};

struct DecimateSummary {
  size_t input_faces = 0, input_vertices = 0;
  size_t removed_components = 0, removed_component_faces = 0;
  size_t output_faces = 0, output_vertices = 0;
  size_t locked_vertices = 0;  // on a label/instance boundary or the mesh border: never removed
  size_t non_manifold_faces = 0;  // faces OpenMesh could not add (a complex edge): copied unchanged
};

// Fails on an invalid mesh (Mesh::Validate) or options. Unreferenced vertices are dropped.
// Vertex normals, when the input has them, are recomputed from the decimated faces.
Expected<Mesh> DecimateMesh(const Mesh& mesh, const DecimateOptions& options, DecimateSummary* summary = nullptr);

// Removes components with fewer than min_faces faces (and unreferenced vertices), keeping every
// attribute; *removed_components counts the dropped components when given.
Mesh RemoveSmallComponents(const Mesh& mesh, size_t min_faces, size_t* removed_components = nullptr);

}  // namespace semslam::mapping
