// view_scene: writes an offline browser viewer of a semantic reconstruction into --out
// (pipeline::RunViewScene, semslam/pipeline/view_scene_tool.h). docs/tools/view_scene.md.
#include <string>

#include "semslam/pipeline/view_scene_tool.h"
#include "semslam/tools/tool_common.h"

namespace {

using namespace semslam;

int Main(int argc, char** argv) {
  tools::ToolMain tool("view_scene", argc, argv);
  pipeline::ViewSceneOptions o;
  CLI::App app{"Write an offline browser viewer (index.html, opens from file:// with no server) of a mesh, "
               "point cloud and trajectories into --out."};
  tool.AddStandardFlags(app);
  std::string mesh, points, trajectory, gt, labels, bundle, eval, objects, out;
  app.add_option("--mesh", mesh, "mesh PLY (fuse_tsdf's mesh.ply: colour, label, confidence, instance); --mesh "
                 "and/or --points");
  app.add_option("--points", points, "point cloud PLY drawn as points (e.g. mvs_depth's cloud)");
  app.add_option("--trajectory", trajectory, "estimated trajectory (TUM or another io format), drawn orange");
  app.add_option("--gt_trajectory", gt, "ground-truth trajectory, drawn green (as given: pass an aligned estimate)");
  app.add_option("--objects", objects, "object map (objects.json: map_objects' output or ground-truth boxes): boxes "
                 "drawn in their class colour, listed with class and score");
  app.add_option("--labels", labels, "labels.csv naming the classes (default: the one beside --mesh, else indoor)");
  app.add_option("--max_faces", o.max_faces, "label-preserving decimation of the mesh to this many faces")
      ->capture_default_str();
  app.add_option("--moving_faces", o.moving_faces, "faces drawn while the camera moves (a coarser decimation, "
                 "which may cross label boundaries; the full mesh once the view is still); 0 = always the full mesh")
      ->capture_default_str();
  app.add_option("--max_points", o.max_points, "points shown at most (every n-th)")->capture_default_str();
  app.add_option("--min_component_faces", o.min_component_faces, "drop mesh components with fewer faces")
      ->capture_default_str();
  app.add_option("--eval", eval, "eval_completeness output folder: colour by error (its rec_accuracy.ply distances)");
  app.add_option("--error_max_m", o.error_max_m, "error colour scale: red at this distance")->capture_default_str();
  app.add_option("--up", o.up, "the world's up axis: z (synthetic, ENU), -y (7-Scenes, TUM camera-convention worlds), ...")
      ->capture_default_str();
  app.add_option("--bundle", bundle, "viewer.js bundle (default: view_scene_web/viewer.js beside the executable)");
  app.add_option("--out", out, "output folder (index.html, viewer.js, scene.js, run.json)")->required();
  if (const int code = tool.Parse(app); code >= 0) return code;
  o.mesh = mesh;
  o.points = points;
  o.trajectory = trajectory;
  o.gt_trajectory = gt;
  o.labels = labels;
  o.bundle = bundle;
  o.eval = eval;
  o.objects = objects;
  o.out = out;
  return tool.Exit(pipeline::RunViewScene(o, tool.context()));
}

}  // namespace

int main(int argc, char** argv) { return semslam::tools::GuardedMain("view_scene", argc, argv, Main); }
