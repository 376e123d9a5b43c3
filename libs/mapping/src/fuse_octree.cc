#include "semslam/mapping/fuse_octree.h"

#include <fmt/format.h>

#include "semslam/core/file_util.h"
#include "semslam/core/logging.h"
#include "semslam/io/ply.h"

namespace semslam::mapping {
namespace fs = std::filesystem;

Status FuseOctreeOptions::Check() const {
  if (!input.from_map.empty()) return InvalidArgument("fuse_octree: --from_map is a fuse_tsdf option");
  if (input.dataset.empty()) return InvalidArgument("fuse_octree: --dataset is required");
  if (input.out_dir.empty()) return InvalidArgument("fuse_octree: --out is required");
  SEMSLAM_RETURN_IF_ERROR(octree.Check());
  if (write_slice && !(slice_z_max_m >= slice_z_min_m))
    return InvalidArgument(fmt::format("--slice_z_m {} {}: the band's top is below its bottom", slice_z_min_m, slice_z_max_m));
  return input.Check();
}

namespace {

// occupied.ply: one vertex per occupied leaf (centre) with colour, and label + confidence when
// labels were fused.
Status WriteOccupiedPly(const fs::path& path, const std::vector<OctreeVoxel>& voxels, bool semantic, bool ascii,
                        double resolution_m) {
  PointCloud cloud;
  for (const OctreeVoxel& v : voxels) {
    cloud.vertices.push_back(v.center.cast<float>());
    cloud.colors.push_back(v.color);
    if (semantic) {
      cloud.labels.push_back(v.label);
      cloud.confidences.push_back(v.confidence);
    }
  }
  io::PlyWriteOptions ply;
  ply.encoding = ascii ? io::PlyEncoding::kAscii : io::PlyEncoding::kBinaryLittleEndian;
  ply.comment = fmt::format("semslam fuse_octree occupied voxel centres resolution {} m", resolution_m);
  return io::WritePly(path, cloud, ply);
}

}  // namespace

Expected<FuseOctreeSummary> RunFuseOctree(const FuseOctreeOptions& options_in) {
  SEMSLAM_RETURN_IF_ERROR(options_in.Check());
  FuseOctreeOptions options = options_in;
  Stopwatch total_watch;
  FuseOctreeSummary summary;
  TimingStats timings;
  SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(options.input.out_dir));
  std::unique_ptr<SemanticOctree> map;
  SEMSLAM_ASSIGN_OR_RETURN(
      const LabelSet label_set,
      FeedFusionFrames(&options.input, "fuse_octree", &summary.input, &timings,
                       [&](const FrameInput& in, const std::string&) -> Status {
                         if (!map) {  // the label plan (classes, skip classes) is resolved by now
                           options.octree.skip_classes = options.input.integrator.skip_classes;
                           map = std::make_unique<SemanticOctree>(options.octree, options.input.semantic);
                         }
                         SEMSLAM_ASSIGN_OR_RETURN(const OctreeInsertStats s, map->Insert(in));
                         summary.input.valid_pixels += s.points;
                         summary.rays += s.rays;
                         summary.free_updates += s.free_updates;
                         summary.occupied_updates += s.occupied_updates;
                         return Status::Ok();
                       }));
  if (!map || summary.occupied_updates == 0)
    return FailedPrecondition(fmt::format(
        "{}: no occupied voxel: no depth in [{}, {}] m (and within --max_range_m {}) in {} frames: check the depth "
        "scale (--depth_units_per_metre) and --min_depth_m/--max_depth_m",
        options.input.dataset.string(), options.octree.min_depth_m, options.octree.max_depth_m,
        options.octree.max_range_m, summary.input.frames_fused));
  Stopwatch write_watch;
  map->Prune();
  const std::vector<OctreeVoxel> voxels = map->OccupiedVoxels();
  summary.nodes = map->num_nodes();
  summary.leaves = map->num_leaves();
  summary.memory_bytes = map->MemoryBytes();
  summary.occupied_voxels = voxels.size();
  for (const OctreeVoxel& v : voxels) summary.labelled_voxels += v.label != 0 ? 1 : 0;
  const fs::path& out = options.input.out_dir;
  SEMSLAM_RETURN_IF_ERROR(map->Save(out / "map.ot"));
  SEMSLAM_RETURN_IF_ERROR(map->SaveColorTree(out / "map_color.ot", options.semantic_colors, label_set));
  SEMSLAM_RETURN_IF_ERROR(WriteOccupiedPly(out / "occupied.ply", voxels, summary.input.semantic, options.ascii_ply,
                                           options.octree.resolution_m));
  SEMSLAM_RETURN_IF_ERROR(label_set.WriteCsv(out / "labels.csv"));
  summary.outputs = {out / "map.ot", out / "map_color.ot", out / "occupied.ply", out / "labels.csv"};
  if (options.write_slice) {
    SEMSLAM_RETURN_IF_ERROR(
        map->SaveSlice(out / "slice.pgm", out / "slice.yaml", options.slice_z_min_m, options.slice_z_max_m));
    summary.outputs.push_back(out / "slice.pgm");
    summary.outputs.push_back(out / "slice.yaml");
  }
  timings.Add("write", write_watch.ElapsedMs());
  for (const std::string& stage : timings.Stages()) summary.timings.emplace_back(stage, timings.Summary(stage));
  summary.total_s = total_watch.ElapsedSeconds();
  summary.peak_rss_bytes = PeakRssBytes();
  return summary;
}

}  // namespace semslam::mapping
