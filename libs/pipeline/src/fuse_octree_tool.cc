#include "semslam/pipeline/fuse_octree_tool.h"

#include "options_json.h"
#include "run_record.h"
#include "staging.h"
#include "semslam/core/file_util.h"
#include "semslam/core/logging.h"

#include <algorithm>
#include <cstdio>

namespace semslam::pipeline {
namespace {

namespace fs = std::filesystem;

Expected<mapping::FuseOctreeSummary> FuseOctreeAndRecord(const mapping::FuseOctreeOptions& o, const fs::path& dir,
                                                         const ToolContext& context) {
  mapping::FuseOctreeOptions staged = o;
  staged.input.out_dir = dir;
  SEMSLAM_ASSIGN_OR_RETURN(mapping::FuseOctreeSummary s, mapping::RunFuseOctree(staged));
  for (auto& p : s.outputs) p = Unstaged(p, dir, o.input.out_dir);
  RunRecord record;
  record.options = nlohmann::json::parse(OptionsToJson(o));
  record.inputs = {{"dataset", o.input.dataset.string()},
                   {"layout", s.input.layout},
                   {"trajectory", o.input.trajectory.empty() ? "ground truth" : o.input.trajectory.string()},
                   {"labels", o.input.labels_dir.string()},
                   {"dataset_frames", s.input.dataset_frames},
                   {"depth_registered_to_color", s.input.depth_registered_to_color}};
  std::vector<std::string> outputs;
  for (const auto& p : s.outputs) outputs.push_back(p.string());
  record.results = {{"frames_selected", s.input.frames_selected},
                    {"frames_fused", s.input.frames_fused},
                    {"frames_unposed", s.input.frames_unposed},
                    {"frames_without_labels", s.input.frames_without_labels},
                    {"semantic", s.input.semantic},
                    {"label_source", s.input.label_source},
                    {"num_classes", s.input.num_classes},
                    {"valid_pixels", s.input.valid_pixels},
                    {"rays", s.rays},
                    {"free_updates", s.free_updates},
                    {"occupied_updates", s.occupied_updates},
                    {"nodes", s.nodes},
                    {"leaves", s.leaves},
                    {"occupied_voxels", s.occupied_voxels},
                    {"labelled_voxels", s.labelled_voxels},
                    {"memory_bytes", s.memory_bytes},
                    {"outputs", outputs}};
  record.timings = StageTimingsToJson(s.timings);
  record.timings["total_s"] = s.total_s;
  record.warnings = s.input.warnings;
  RecordSkippedFrames(o.input.skip_bad_frames, s.input.skipped_frames, &record);
  SEMSLAM_RETURN_IF_ERROR(WriteRunJson(dir, context, record));
  return s;
}

}  // namespace

Expected<mapping::FuseOctreeSummary> RunFuseOctreeTool(const mapping::FuseOctreeOptions& options,
                                                       const ToolContext& context) {
  mapping::FuseOctreeOptions o = options;
  if (context.quiet && !o.input.progress) o.input.progress = SilentProgress();
  SEMSLAM_ASSIGN_OR_RETURN(mapping::FuseOctreeSummary s, RunStaged(o.input.out_dir, context, [&](const fs::path& dir) {
                             return FuseOctreeAndRecord(o, dir, context);
                           }));
  SEMSLAM_LOG_INFO("fuse_octree: {} frames fused, {} occupied voxels ({} labelled), {} nodes, insertion {:.2f} ms/frame "
                   "-> {}",
                   s.input.frames_fused, s.occupied_voxels, s.labelled_voxels, s.nodes,
                   [&] {
                     for (const auto& t : s.timings)
                       if (t.first == "integrate") return t.second.median_ms;
                     return 0.0;
                   }(),
                   (options.input.out_dir / "map.ot").string());
  return s;
}

}  // namespace semslam::pipeline

namespace semslam::pipeline {
namespace {

namespace fs = std::filesystem;

struct OctreeQueryLine {
  std::string text;    // as given
  std::string source;  // "--query 2" or "FILE:7"
};

Expected<std::vector<double>> OctreeQueryNumbers(const std::vector<std::string>& tokens, const OctreeQueryLine& q) {
  std::vector<double> v;
  for (size_t i = 1; i < tokens.size(); ++i) {
    double x = 0;
    if (!ParseDouble(tokens[i], &x))
      return InvalidArgument(q.source + ": '" + tokens[i] + "' is not a finite number in query '" + q.text + "'");
    v.push_back(x);
  }
  return v;
}

const char* OctreeStateName(mapping::OctreeCellState s) {
  switch (s) {
    case mapping::OctreeCellState::kFree: return "free";
    case mapping::OctreeCellState::kOccupied: return "occupied";
    default: return "unknown";
  }
}

nlohmann::json OctreeLabelJson(const mapping::LabelPosterior& p, const LabelSet& labels) {
  const LabelInfo* info = labels.FindById(p.label);
  return {{"label", p.label}, {"class", info != nullptr ? info->name : ""}, {"probability", p.probability}};
}

Expected<nlohmann::json> AnswerOctreeQuery(const mapping::SemanticOctree& map, const LabelSet& labels,
                                           const OctreeQueryLine& q) {
  const std::vector<std::string> tokens = SplitWhitespace(q.text);
  const std::string kind = tokens.empty() ? "" : tokens[0];
  SEMSLAM_ASSIGN_OR_RETURN(const std::vector<double> v, OctreeQueryNumbers(tokens, q));
  nlohmann::json a = {{"query", q.text}};
  if (kind == "point" && v.size() == 3) {
    const Eigen::Vector3d p(v[0], v[1], v[2]);
    a["state"] = OctreeStateName(map.StateAt(p));
    a.update(OctreeLabelJson(map.LabelAt(p), labels));
  } else if (kind == "ray" && (v.size() == 6 || v.size() == 7)) {
    const Eigen::Vector3d o(v[0], v[1], v[2]), d(v[3], v[4], v[5]);
    if (!(d.norm() > 0)) return InvalidArgument(q.source + ": the ray's direction is zero in '" + q.text + "'");
    Eigen::Vector3d hit;
    const bool found = map.CastRay(o, d, v.size() == 7 ? v[6] : -1.0, &hit);
    a["hit"] = found;
    if (found) {
      a["point"] = {hit.x(), hit.y(), hit.z()};
      a["distance_m"] = (hit - o).norm();
      a.update(OctreeLabelJson(map.LabelAt(hit), labels));
    }
  } else if (kind == "box" && v.size() == 6) {
    const Eigen::Vector3d lo(v[0], v[1], v[2]), hi(v[3], v[4], v[5]);
    if (!(hi.array() >= lo.array()).all())
      return InvalidArgument(q.source + ": the box's upper corner is below its lower corner in '" + q.text + "'");
    const auto c = map.CountCells(lo, hi);
    a["unknown"] = c.unknown;
    a["free"] = c.free;
    a["occupied"] = c.occupied;
  } else {
    return InvalidArgument(q.source + ": expected 'point X Y Z', 'ray OX OY OZ DX DY DZ [MAX_RANGE_M]' or 'box X0 Y0 "
                           "Z0 X1 Y1 Z1', got '" + q.text + "'");
  }
  return a;
}

Expected<std::vector<OctreeQueryLine>> CollectOctreeQueries(const OctreeQueryOptions& o) {
  std::vector<OctreeQueryLine> lines;
  for (size_t i = 0; i < o.queries.size(); ++i) lines.push_back({Trim(o.queries[i]), "--query " + std::to_string(i + 1)});
  if (!o.query_file.empty()) {
    SEMSLAM_ASSIGN_OR_RETURN(const std::string text, ReadFileToString(o.query_file));
    const std::vector<std::string> file_lines = SplitString(text, '\n');
    for (size_t i = 0; i < file_lines.size(); ++i) {
      const std::string line = Trim(file_lines[i]);
      if (!line.empty() && line[0] != '#') lines.push_back({line, o.query_file.string() + ":" + std::to_string(i + 1)});
    }
  }
  if (lines.empty()) return InvalidArgument("--map: no query given (--query or --query_file)");
  return lines;
}

}  // namespace

Status RunOctreeQueries(const OctreeQueryOptions& o) {
  SEMSLAM_ASSIGN_OR_RETURN(const std::vector<OctreeQueryLine> queries, CollectOctreeQueries(o));
  const fs::path map_path = fs::is_directory(o.map) ? o.map / "map.ot" : o.map;
  const fs::path labels_path = map_path.parent_path() / "labels.csv";
  LabelSet labels;
  if (fs::exists(labels_path)) {
    SEMSLAM_ASSIGN_OR_RETURN(labels, LabelSet::ReadCsv(labels_path));
  }
  mapping::SemanticOptions semantic;
  int max_id = 0;
  for (const LabelInfo& l : labels.labels()) max_id = std::max<int>(max_id, l.id);
  semantic.num_classes = std::max<int>({2, static_cast<int>(labels.size()), max_id + 1});
  SEMSLAM_ASSIGN_OR_RETURN(const mapping::SemanticOctree map, mapping::SemanticOctree::Load(map_path, semantic));
  nlohmann::json answers = nlohmann::json::array();
  for (const OctreeQueryLine& q : queries) {
    SEMSLAM_ASSIGN_OR_RETURN(nlohmann::json a, AnswerOctreeQuery(map, labels, q));
    answers.push_back(std::move(a));
  }
  for (const auto& a : answers) std::printf("%s\n", a.dump().c_str());
  if (!o.out_file.empty()) return AtomicWriteString(o.out_file, answers.dump(1) + "\n");
  return Status::Ok();
}

}  // namespace semslam::pipeline
