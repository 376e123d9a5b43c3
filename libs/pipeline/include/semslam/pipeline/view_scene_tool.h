// view_scene's writer as a library call (the view_scene tool, eval_completeness --viewer and the
// studies use it): an offline browser viewer of a semantic reconstruction written into `out`:
// index.html + viewer.js (the three.js bundle, built from tools/view_scene/web) + scene.js (the
// geometry, base64 in a script: file:// pages cannot fetch files) + run.json. docs/tools/view_scene.md.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

#include "semslam/core/status.h"
#include "semslam/pipeline/tool_context.h"

namespace semslam::pipeline {

struct ViewSceneOptions {
  // mesh (with faces) and/or points: at least one.
  std::filesystem::path mesh, points, trajectory, gt_trajectory, labels, bundle, eval, objects, out;
  double error_max_m = 0.05;  // red at this error
  std::string up = "z";       // the world's up axis for the page's camera: x, y, z, -x, -y or -z
  size_t max_faces = 300000;  // decimation budget of the page's mesh
  // Faces drawn while the camera moves: a coarser decimation of the shown mesh (it may cross label
  // boundaries), swapped for the full mesh once the view is still; 0 = always the full mesh.
  // The default holds 30 frames per second in headless software rendering (docs/tools/view_scene.md).
  size_t moving_faces = 20000;
  size_t max_points = 300000;
  size_t min_component_faces = 0;
};

struct ViewSceneSummary {
  size_t mesh_faces = 0, shown_faces = 0, shown_vertices = 0, shown_points = 0, shown_objects = 0;
  size_t moving_faces = 0;  // faces of the moving-camera mesh (0: the full mesh is drawn while moving too)
};

// Writes the page into o.out (staged: a failed run leaves o.out as it was). Errors name the file.
Expected<ViewSceneSummary> RunViewScene(const ViewSceneOptions& options, const ToolContext& context);

}  // namespace semslam::pipeline
