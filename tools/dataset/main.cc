// dataset: inspect, convert and list datasets.
//   dataset info PATH [--json] [--layout L]
//   dataset convert PATH --to tum|colmap OUT [--first_frame F] [--stride N] [--max_frames M]
//   dataset list [--json]
//   dataset synth ...            (when libs/synth is built)
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "semslam/core/logging.h"
#include "semslam/core/timer.h"
#include "semslam/datasets/dataset_ops.h"
#include "semslam/datasets/frame_source.h"
#include "semslam/pipeline/dataset_tool.h"
#include "semslam/tools/tool_common.h"
#ifdef SEMSLAM_HAVE_SYNTH
#include "synth_command.h"
#endif
#ifdef SEMSLAM_HAVE_OBJECTS
#include "cooccurrence_command.h"
#endif

namespace {

namespace fs = std::filesystem;
namespace ds = semslam::datasets;

struct RegistryEntry {
  const char* name;
  const char* url;
  const char* sha256;
  const char* licence;
  const char* layout;
  const char* notes;
};

const RegistryEntry kRegistry[] = {
#include "semslam_dataset_registry.inc"
};

// The data dir and where it came from: $SEMSLAM_DATA_DIR; else a SEMSLAM_DATA_DIR set at
// configure time (-DSEMSLAM_DATA_DIR=...); else ../shared/data from the current directory, else
// beside the source tree, when it exists (checked now, not when the build was configured); else
// <build>/data, where the download targets unpack by default. Always absolute.
struct DataDirChoice {
  fs::path dir;
  std::string source;
};

DataDirChoice DataDir() {
  std::error_code ec;
  if (const char* v = std::getenv("SEMSLAM_DATA_DIR"); v != nullptr && *v != '\0')
    return {fs::absolute(v, ec).lexically_normal(), "$SEMSLAM_DATA_DIR"};
  if (SEMSLAM_DATA_DIR_EXPLICIT) return {fs::path(SEMSLAM_DEFAULT_DATA_DIR), "-DSEMSLAM_DATA_DIR at configure time"};
  const fs::path from_cwd = fs::path("..") / "shared" / "data";
  if (fs::is_directory(from_cwd, ec))
    return {fs::absolute(from_cwd, ec).lexically_normal(), "../shared/data from the current directory"};
  if (fs::is_directory(SEMSLAM_SOURCE_SHARED_DATA_DIR, ec))
    return {fs::path(SEMSLAM_SOURCE_SHARED_DATA_DIR), "../shared/data beside the source tree"};
  return {fs::path(SEMSLAM_BUILD_DATA_DIR), "the build's data/ folder (no ../shared/data found)"};
}

void AddOpenOptions(CLI::App* cmd, ds::OpenOptions* o) {
  std::string layouts = "auto";
  for (const auto& l : ds::SupportedLayouts()) layouts += ", " + l;
  cmd->add_option("--layout", o->layout, "dataset layout: " + layouts)->capture_default_str();
  cmd->add_option("--max_time_diff_s", o->max_time_diff_s, "rgb/depth (and GT) association tolerance in seconds")
      ->capture_default_str();
  cmd->add_option("--time_offset_s", o->time_offset_s, "seconds added to depth stamps before association (TUM)")
      ->capture_default_str();
  cmd->add_option("--max_gt_gap_s", o->max_gt_gap_s, "largest GT pose gap (s) interpolated across for a frame's GT")
      ->capture_default_str();
  // Spellings before units were part of every time flag (hidden, deprecated).
  semslam::tools::AddDeprecatedAlias(*cmd, "--max_time_diff", "--max_time_diff_s", o->max_time_diff_s);
  semslam::tools::AddDeprecatedAlias(*cmd, "--time_offset", "--time_offset_s", o->time_offset_s);
  semslam::tools::AddDeprecatedAlias(*cmd, "--max_gt_gap", "--max_gt_gap_s", o->max_gt_gap_s);
}

int RunList(bool json) {
  const DataDirChoice choice = DataDir();
  const fs::path& data = choice.dir;
  if (json) {
    nlohmann::json j;
    j["data_dir"] = data.string();
    j["data_dir_source"] = choice.source;
    j["datasets"] = nlohmann::json::array();
    for (const auto& e : kRegistry) {
      std::error_code ec;
      j["datasets"].push_back({{"name", e.name},
                               {"url", e.url},
                               {"sha256", e.sha256},
                               {"licence", e.licence},
                               {"layout", e.layout},
                               {"notes", e.notes},
                               {"local", fs::exists(data / e.name, ec)}});
    }
    std::cout << j.dump(2) << std::endl;
    return 0;
  }
  std::cout << "data dir: " << data.string() << " (" << choice.source << "; set SEMSLAM_DATA_DIR to change it)\n";
  std::cout << "download one with: cmake --build <build> --target dataset-<name>\n\n";
  for (const auto& e : kRegistry) {
    std::error_code ec;
    const bool local = fs::exists(data / e.name, ec);
    std::cout << e.name << "  [" << e.layout << "]" << (local ? "  (local)" : "") << "\n    " << e.url
              << "\n    licence: " << e.licence
              << (e.sha256[0] ? std::string("; sha256 ") + e.sha256 : "; sha256 unknown") << "\n    " << e.notes
              << "\n";
  }
  return 0;
}

// "dataset <subcommand>" for messages and run.json ("dataset" when argv names none).
std::string ToolName(int argc, char** argv) {
  for (const char* sub : {"info", "convert", "list", "synth", "cooccurrence"})
    if (argc > 1 && std::string(argv[1]) == sub) return std::string("dataset ") + sub;
  return "dataset";
}

int Main(int argc, char** argv) {
  semslam::tools::ToolMain tool(ToolName(argc, argv), argc, argv);
  semslam::pipeline::DatasetInfoOptions info_options;
  ds::ConvertOptions conv;
  semslam::Status preload = semslam::Status::Ok();
  if (tool.context().tool == "dataset info") preload = tool.PreloadConfig(&info_options.open);
  if (tool.context().tool == "dataset convert") preload = tool.PreloadConfig(&conv);
  if (!preload.ok()) return tool.Fail(preload);

  CLI::App app{"dataset: inspect (info), convert (convert --to tum / colmap) and list (list) RGB-D / visual-inertial datasets; "
               "generate (synth) and learn object co-occurrence (cooccurrence)"};
  app.require_subcommand(1);
  app.fallthrough();  // --config / --log_level / --quiet also after the subcommand
  tool.AddStandardFlags(app);

  // info
  auto* info = app.add_subcommand("info", "summary of a dataset folder: layout, frames, rate, camera, depth, IMU, GT");
  std::string info_path;
  info->add_option("path", info_path, "dataset folder")->required();
  info->add_flag("--json", info_options.json, "print one JSON object instead of text");
  info->add_flag("--strict", info_options.strict, "exit 2 when the dataset has error diagnostics");
  info->add_option("--depth_samples", info_options.summary.depth_samples, "frames decoded for the depth statistics")
      ->capture_default_str();
  AddOpenOptions(info, &info_options.open);

  // convert
  auto* convert =
      app.add_subcommand("convert", "write a TUM-layout copy (depth at 5000 units/m) of any supported dataset, or "
                                    "(--to colmap) a COLMAP workspace with its ground-truth poses");
  std::string conv_in = conv.input.string(), conv_out = conv.output.string();
  convert->add_option("path", conv_in, "input dataset folder")->required(conv.input.empty());
  convert->add_option("out", conv_out, "output folder (created; must be empty unless --overwrite)")
      ->required(conv.output.empty());
  convert->add_option("--to", conv.to,
                      "output layout: tum, or colmap (images/, sparse/{cameras,images,points3D}.txt with the GT "
                      "poses, empty points3D)")
      ->capture_default_str();
  convert->add_flag("--overwrite", conv.overwrite, "replace a non-empty output folder");
  convert->add_option("--first_frame", conv.first_frame, "first frame index")->capture_default_str();
  convert->add_option("--stride", conv.stride, "use every n-th frame")->capture_default_str();
  convert->add_option("--max_frames", conv.max_frames, "at most this many frames (0: all)")->capture_default_str();
  AddOpenOptions(convert, &conv.open);

  // list
  auto* list = app.add_subcommand("list", "the datasets semslam knows (datasets.cmake registry) and which are local");
  bool list_json = false;
  list->add_flag("--json", list_json, "print JSON");

  std::function<int()> run_synth;
#ifdef SEMSLAM_HAVE_SYNTH
  if (semslam::Status s = semslam::tools::AddSynthSubcommand(app, tool, &run_synth); !s.ok()) return tool.Fail(s);
#endif

  std::function<int()> run_cooccurrence;
#ifdef SEMSLAM_HAVE_OBJECTS
  semslam::tools::AddCooccurrenceSubcommand(app, tool, &run_cooccurrence);
#endif

  if (const int code = tool.Parse(app); code >= 0) return code;

  if (info->parsed()) {
    info_options.path = info_path;
    return tool.Exit(semslam::pipeline::RunDatasetInfoTool(info_options, tool.context()));
  }
  if (convert->parsed()) {
    conv.input = conv_in;
    conv.output = conv_out;
    return tool.Exit(semslam::pipeline::RunConvertTool(conv, tool.context()));
  }
  if (list->parsed()) return RunList(list_json);
  if (run_synth && app.got_subcommand("synth")) return run_synth();
  if (run_cooccurrence && app.got_subcommand("cooccurrence")) return run_cooccurrence();
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return semslam::tools::GuardedMain("dataset", argc, argv, Main); }
