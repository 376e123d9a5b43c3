// segment: per-frame semantic segmentation or object detection on the CPU (OpenCV dnn), over a
// folder of images or a dataset's colour frames. See docs/tools/segment.md.
#include "semslam/pipeline/segment_tool.h"
#include "semslam/tools/tool_common.h"

namespace {

int Main(int argc, char** argv) {
  using namespace semslam;
  tools::ToolMain tool("segment", argc, argv);
  segmentation::SegmentRunOptions o;
  if (Status s = tool.PreloadConfig(&o); !s.ok()) return tool.Fail(s);
  std::string images = o.images_dir.string(), dataset = o.dataset.string(), model_config = o.model_config.string();
  std::string models_root = o.models_root.string(), out = o.out.string(), keyframes = o.keyframes.string();
  std::string cooccurrence = o.cooccurrence.string();
  CLI::App app{"segment: semantic segmentation / object detection per frame with OpenCV dnn (docs/tools/segment.md)"};
  tool.AddStandardFlags(app);
  app.add_option("--images", images, "folder of images (outputs named by file stem)");
  app.add_option("--dataset", dataset, "dataset folder (any layout `dataset info` reads; names = colour file stems)");
  app.add_option("--layout", o.dataset_layout, "dataset layout (auto detects)")->capture_default_str();
  app.add_flag("--skip_bad_frames", o.skip_bad_frames,
               "with --dataset: leave out frames whose colour or depth image is missing, corrupt or of the wrong type "
               "or size (a warning naming the file each; run.json results.skipped_frames lists them)");
  app.add_option("--model_config,--model", model_config, "model YAML (configs/models/*.yaml)")
      ->required(o.model_config.empty());
  app.add_option("--models_root", models_root,
                 "folder the config's model paths are relative to (default: $SEMSLAM_MODELS_DIR, ../shared/models "
                 "from the current directory, else the source tree's ../shared/models)");
  app.add_option("--out", out, "output folder")->required(o.out.empty());
  app.add_option("--stride", o.stride, "use every n-th frame")->capture_default_str();
  app.add_option("--keyframes", keyframes, "file listing frames to use (names, indices or stamps in s, one per line)");
  app.add_option("--max_frames", o.max_frames, "stop after this many frames (0 = all)")->capture_default_str();
  app.add_flag("--indoor", o.indoor,
               "write indoor label ids: network classes mapped (docs/labels.md) + floor/wall/ceiling from depth");
  app.add_option("--gravity", o.gravity, "gravity for --indoor: auto, dataset, imu or planes")->capture_default_str();
  app.add_option("--topk", o.topk, "also write the k most probable classes per pixel (topk/)")->capture_default_str();
  app.add_flag("--overlay", o.overlay, "write colour overlays (overlay/*.jpg)");
  bool no_confidence = false, no_instances = false, plain = false;
  app.add_flag("--no_confidence", no_confidence, "do not write confidence/");
  app.add_flag("--no_instance_masks", no_instances, "detection models: no instances/ from depth");
  app.add_flag("--temporal_refinement", o.temporal_refinement,
               "carry labels across consecutive frames by depth reprojection (needs depth + GT poses)");
  app.add_flag("--object_crf", o.object_crf, "detection models: object co-occurrence CRF (needs --cooccurrence)");
  app.add_option("--cooccurrence", cooccurrence, "CSV of C x C class co-occurrence counts");
  app.add_option("--threads", o.backend.threads, "OpenCV threads (0 = OpenCV default: all cores)")->capture_default_str();
  app.add_flag("--plain_preprocessing", plain, "use cv::dnn::blobFromImage instead of the lookup-table fast path");
  app.add_option("--min_object_confidence", o.merge.min_object_confidence,
                 "--indoor: network objects below this confidence yield to structure classes")
      ->capture_default_str();
  app.add_option("--structure_step_px", o.structure.grid_step_px, "structure labeller grid step (px; 0 = auto: max(width, height) / 160)")->capture_default_str();
  // Spellings before units were part of every length/time flag (hidden, deprecated).
  tools::AddDeprecatedAlias(app, "--structure_step", "--structure_step_px", o.structure.grid_step_px);
  if (const int code = tool.Parse(app); code >= 0) return code;

  o.images_dir = images;
  o.dataset = dataset;
  o.model_config = model_config;
  o.models_root = models_root;
  o.out = out;
  o.keyframes = keyframes;
  o.cooccurrence = cooccurrence;
  if (no_confidence) o.confidence = false;
  if (no_instances) o.instance_masks = false;
  if (plain) o.backend.fast_path = false;
  return tool.Exit(pipeline::RunSegmentTool(o, tool.context()));
}

}  // namespace

int main(int argc, char** argv) { return semslam::tools::GuardedMain("segment", argc, argv, Main); }
