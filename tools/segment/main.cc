// segment: per-frame semantic segmentation or object detection on the CPU (OpenCV dnn), over a
// folder of images or a dataset's colour frames. See docs/tools/segment.md.
#include <iostream>

#include "semslam/core/logging.h"
#include "semslam/segmentation/segment_run.h"
#include "semslam/tools/tool_common.h"

int main(int argc, char** argv) {
  using namespace semslam;
  segmentation::SegmentRunOptions o;
  tools::CommonFlags common;
  std::string images, dataset, model_config, models_root, out, keyframes, cooccurrence;
  CLI::App app{"segment: semantic segmentation / object detection per frame with OpenCV dnn (docs/tools/segment.md)"};
  app.add_option("--images", images, "folder of images (outputs named by file stem)");
  app.add_option("--dataset", dataset, "dataset folder (any layout `dataset info` reads; names = colour file stems)");
  app.add_option("--layout", o.dataset_layout, "dataset layout (auto detects)")->capture_default_str();
  app.add_option("--model_config,--model", model_config, "model YAML (configs/models/*.yaml)")->required();
  app.add_option("--models_root", models_root,
                 "folder the config's model paths are relative to (default: $SEMSLAM_MODELS_DIR, ../shared/models "
                 "from the current directory, else the source tree's ../shared/models)");
  app.add_option("--out", out, "output folder")->required();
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
  app.add_option("--structure_step", o.structure.grid_step_px, "structure labeller grid step (px; 0 = auto: max(width, height) / 160)")->capture_default_str();
  tools::AddCommonFlags(app, &common);
  if (int code = tools::ParseOrExit(app, argc, argv); code >= 0) return code;
  if (Status s = tools::ApplyCommonFlags(common); !s.ok()) return tools::ReportStatus("segment", s);

  o.images_dir = images;
  o.dataset = dataset;
  o.model_config = model_config;
  o.models_root = models_root;
  o.out = out;
  o.keyframes = keyframes;
  o.cooccurrence = cooccurrence;
  o.confidence = !no_confidence;
  o.instance_masks = !no_instances;
  o.backend.fast_path = !plain;
  if (common.quiet) o.progress = SilentProgress();

  auto summary = segmentation::RunSegment(o);
  if (!summary.ok()) return tools::ReportStatus("segment", summary.status());

  tools::RunInfo info;
  info.tool = "segment";
  info.command_line = tools::CommandLine(argc, argv);
  info.options = segmentation::OptionsToJson(o);
  info.inputs = {{"images", images}, {"dataset", dataset}, {"model_config", model_config}};
  info.results = segmentation::SummaryToJson(*summary);
  for (size_t i = 0; i < summary->stages.size(); ++i) {
    const TimingSummary& t = summary->timings[i];
    info.timings[summary->stages[i]] = {{"count", t.count},     {"mean_ms", t.mean_ms}, {"median_ms", t.median_ms},
                                        {"p95_ms", t.p95_ms},   {"min_ms", t.min_ms},   {"max_ms", t.max_ms},
                                        {"total_ms", t.total_ms}};
  }
  if (Status s = tools::WriteRunJson(out, info); !s.ok()) return tools::ReportStatus("segment", s);
  double frame_ms = 0, inference_ms = 0;
  for (size_t i = 0; i < summary->stages.size(); ++i) {
    if (summary->stages[i] == "frame_total") frame_ms = summary->timings[i].median_ms;
    if (summary->stages[i] == "inference") inference_ms = summary->timings[i].median_ms;
  }
  SEMSLAM_LOG_INFO("segment: {} frames with {}, median {:.1f} ms per frame (inference {:.1f} ms); {}", summary->frames,
                   summary->model_name, frame_ms, inference_ms, (std::filesystem::path(out) / "run.json").string());
  return 0;
}
