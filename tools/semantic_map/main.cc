// semantic_map: segment + fuse_tsdf in one process, segmentation of the next frame overlapping
// the integration of the current one (or --sequential). docs/tools/semantic_map.md.
#include <string>

#include "semslam/pipeline/semantic_map_tool.h"
#include "semslam/tools/tool_common.h"

namespace {

int Main(int argc, char** argv) {
  using namespace semslam;
  tools::ToolMain tool("semantic_map", argc, argv);
  pipeline::SemanticMapOptions o;
  if (Status s = tool.PreloadConfig(&o); !s.ok()) return tool.Fail(s);
  mapping::FuseTsdfOptions& f = o.fuse;
  segmentation::SegmentRunOptions& g = o.segment;
  CLI::App app{"semantic_map: segment each keyframe with a segmentation model and fuse every frame's depth (and the "
               "keyframes' labels) into a TSDF mesh in one process (docs/tools/semantic_map.md)"};
  tool.AddStandardFlags(app);
  std::string dataset = f.dataset.string(), trajectory = f.trajectory.string(), transform = f.transform.string();
  std::string out = f.out_dir.string(), model_config = g.model_config.string(), models_root = g.models_root.string();
  std::string color_by = mapping::MeshColorModeName(f.mesher.color_mode);
  int threads = f.integrator.num_threads;
  bool no_color = false, no_confidence = false;
  app.add_option("--dataset", dataset, "dataset folder (any layout datasets::OpenDataset reads)")
      ->required(f.dataset.empty());
  app.add_option("--layout", f.layout, "dataset layout, or auto")->capture_default_str();
  app.add_option("--trajectory", trajectory, "world_from_cam trajectory matched by stamp; default: ground truth");
  app.add_option("--transform", transform, "4x4 transform file applied to every --trajectory pose");
  app.add_flag("--skip_unposed_frames", f.skip_unposed_frames, "skip frames the trajectory does not cover");
  app.add_flag("--skip_bad_frames", f.skip_bad_frames,
               "leave out frames whose colour or depth image is missing or corrupt (a warning each)");
  app.add_option("--model_config,--model", model_config, "segmentation model YAML (configs/models/*.yaml)")
      ->required(g.model_config.empty());
  app.add_option("--models_root", models_root,
                 "folder the config's model paths are relative to (default as segment's: $SEMSLAM_MODELS_DIR, "
                 "../shared/models)");
  app.add_flag("--indoor", g.indoor, "indoor label ids: network classes mapped + floor/wall/ceiling from depth");
  app.add_option("--gravity", g.gravity, "gravity for --indoor: auto, dataset, imu or planes")->capture_default_str();
  app.add_flag("--no_confidence", no_confidence, "fuse labels without the network's confidence");
  app.add_option("--label_stride", o.label_stride,
                 "keyframes: segment only frames whose dataset index is a multiple of N (segment --stride N's "
                 "frames); the others are fused as geometry")
      ->capture_default_str();
  app.add_flag("--sequential", o.sequential,
               "segment in the integrating thread, no overlap (the reference for the pipelined default)");
  app.add_option("--segment_threads", g.backend.threads,
                 "OpenCV threads of the network (cv::setNumThreads, process-wide; 0: OpenCV's default, all cores)")
      ->capture_default_str();
  app.add_option("--threads", threads, "fusion worker threads (0: all cores)")->capture_default_str();
  app.add_option("--prefetch_frames", f.prefetch_frames, "frames decoded and segmented ahead (pipelined)")
      ->capture_default_str();
  app.add_option("--skip_classes", f.skip_classes, "classes not fused (names or ids)")->capture_default_str();
  app.add_option("--out", out, "output folder")->required(f.out_dir.empty());
  app.add_option("--voxel_size_m", f.voxel_size_m, "voxel size in metres")->capture_default_str();
  app.add_option("--truncation_m", f.integrator.truncation_m, "truncation in metres (0: --truncation_voxels)")
      ->capture_default_str();
  app.add_option("--truncation_voxels", f.integrator.truncation_voxels, "truncation in voxels")->capture_default_str();
  app.add_option("--max_depth_m", f.integrator.max_depth_m, "ignore depth above")->capture_default_str();
  app.add_option("--first_frame", f.first_frame, "first frame index")->capture_default_str();
  app.add_option("--stride", f.stride, "fuse every n-th frame")->capture_default_str();
  app.add_option("--max_frames", f.max_frames, "at most this many fused frames (0: all)")->capture_default_str();
  app.add_flag("--no_color", no_color, "do not read or fuse colour");
  app.add_option("--color_by", color_by, "mesh colour: rgb, semantic or confidence")->capture_default_str();
  app.add_option("--min_label_observations", f.mesher.min_label_observations,
                 "a voxel's label counts after this many label measurements")
      ->capture_default_str();
  if (const int code = tool.Parse(app); code >= 0) return code;

  auto color_mode = mapping::ParseMeshColorMode(color_by);
  if (!color_mode.ok()) return tool.Fail(color_mode.status());
  f.dataset = dataset;
  f.trajectory = trajectory;
  f.transform = transform;
  f.out_dir = out;
  f.mesher.color_mode = *color_mode;
  f.integrator.num_threads = threads;
  f.mesher.num_threads = threads;
  if (no_color) f.use_color = false;
  g.model_config = model_config;
  g.models_root = models_root;
  if (no_confidence) g.confidence = false;
  return tool.Exit(pipeline::RunSemanticMapTool(o, tool.context()));
}

}  // namespace

int main(int argc, char** argv) { return semslam::tools::GuardedMain("semantic_map", argc, argv, Main); }
