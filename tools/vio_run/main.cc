// vio_run: RGB-D (visual-inertial with --imu auto|on) odometry over a dataset folder.
//   vio_run --dataset PATH --out DIR [--config FILE] [--seed S] [--imu auto|on|off] [--loop_closure on|off]
// Writes DIR/trajectory.txt (TUM, one pose per input frame, world_from_cam; loop-closed when
// --loop_closure on), odometry.txt (the causal estimate), keyframes.txt, loops.txt,
// timings.csv, features.csv, tracking.txt and run.json.
//   vio_run --train_vocabulary OUT --train_dataset DIR [--train_dataset DIR ...] [--train_stride N]
// trains the loop-closure vocabulary on the ORB descriptors of the datasets' frames.
#include "semslam/core/logging.h"
#include "semslam/core/memory.h"
#include "semslam/pipeline/vio_tool.h"
#include "semslam/tools/tool_common.h"

namespace {

int Main(int argc, char** argv) {
  semslam::RetainFreedHeapMemory();
  using namespace semslam;
  tools::ToolMain tool("vio_run", argc, argv);
  vio::VioRunOptions o;
  if (Status s = tool.PreloadConfig(&o); !s.ok()) return tool.Fail(s);
  std::string dataset = o.dataset.string(), out = o.out_dir.string(), labels = o.labels_dir.string();
  std::string detector = vio::DetectorTypeName(o.odometry.tracker.detector);

  CLI::App app{"RGB-D / visual-inertial odometry (FAST + KLT front-end, Ceres sliding window) over a dataset folder"};
  tool.AddStandardFlags(app);
  app.add_option("--dataset", dataset, "dataset folder (any layout the datasets library reads; required unless --train_vocabulary)");
  app.add_option("--out", out, "output folder (required unless --train_vocabulary)");
  app.add_option("--seed", o.seed, "RANSAC seed")->capture_default_str();
  app.add_option("--first_frame", o.first_frame, "first frame index")->capture_default_str();
  app.add_option("--stride", o.stride, "use every n-th frame")->capture_default_str();
  app.add_option("--max_frames", o.max_frames, "at most this many frames (0: all)")->capture_default_str();
  app.add_option("--imu", o.imu, "auto (visual-inertial when the dataset has IMU samples with a gyroscope, the default), on (required) or off (visual only)")
      ->capture_default_str();
  app.add_option("--loop_closure", o.loop_closure,
                 "on (keyframe loop detection + pose graph; trajectory.txt loop-closed) or off")
      ->capture_default_str();
  std::string vocabulary = o.vocabulary.string();
  app.add_option("--vocabulary", vocabulary, "loop-closure vocabulary file (default: configs/vio/vocabulary.bin)");
  vio::VocabularyTrainingOptions train;
  train.orb = o.loop.orb;
  std::string train_out;
  std::vector<std::string> train_datasets;
  app.add_option("--train_vocabulary", train_out,
                 "train a vocabulary on --train_dataset folders, write it to this file, and exit");
  app.add_option("--train_dataset", train_datasets, "dataset folder for --train_vocabulary (repeatable)");
  app.add_option("--train_stride", train.stride, "--train_vocabulary: every n-th frame")->capture_default_str();
  app.add_option("--train_levels", train.vocabulary.levels, "--train_vocabulary: tree levels L")->capture_default_str();
  app.add_option("--train_branching", train.vocabulary.branching, "--train_vocabulary: branching k")
      ->capture_default_str();
  app.add_option("--layout", o.layout, "dataset layout or auto")->capture_default_str();
  app.add_flag("--skip_bad_frames", o.skip_bad_frames,
               "leave out frames whose colour or depth image is missing, corrupt or of the wrong type or size (no pose "
               "in trajectory.txt; a warning naming the file each; run.json results.skipped_frames lists them)");
  app.add_option("--detector", detector, "fast, shi_tomasi or orb")->capture_default_str();
  app.add_option("--max_features", o.odometry.tracker.max_features, "target number of tracked features")
      ->capture_default_str();
  app.add_option("--labels", labels, "segment output folder: pixels of --dynamic_classes are ignored");
  app.add_option("--dynamic_classes", o.dynamic_classes, "class ids to ignore (default with --labels: the class named dynamic in its labels.csv, e.g. map_objects OUT/dynamic, else person)");
  app.add_option("--unregistered_depth", o.unregistered_depth,
                 "depth not registered to colour: register (reproject with the depth camera) or as_is")
      ->capture_default_str();
  if (const int code = tool.Parse(app); code >= 0) return code;
  if (!train_out.empty()) {
    train.out = train_out;
    for (const std::string& d : train_datasets) train.datasets.emplace_back(d);
    train.vocabulary.seed = o.seed;
    auto trained = vio::TrainVocabularyFromDatasets(train);
    if (trained.ok())
      SEMSLAM_LOG_INFO("vio_run: vocabulary {} from {} images ({} descriptors): {} words, {} nodes, {} bytes, {:.1f} s",
                       train_out, trained->images, trained->descriptors, trained->words, trained->nodes,
                       trained->bytes, trained->seconds);
    return tool.Exit(trained);
  }

  auto d = vio::ParseDetectorType(detector);
  if (!d.ok()) return tool.Fail(d.status());
  o.odometry.tracker.detector = *d;
  o.dataset = dataset;
  o.out_dir = out;
  o.labels_dir = labels;
  o.vocabulary = vocabulary;
  if (Status s = o.Check(); !s.ok()) return tool.Fail(s);  // --dataset / --out given (not required with --train_vocabulary)
  return tool.Exit(pipeline::RunVioTool(o, tool.context()));
}

}  // namespace

int main(int argc, char** argv) { return semslam::tools::GuardedMain("vio_run", argc, argv, Main); }
