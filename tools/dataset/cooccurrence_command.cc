// `dataset cooccurrence GT_OBJECTS.json... --out TABLE.csv [--radius_m R]`.
#include "cooccurrence_command.h"

#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "semslam/io/object_map_io.h"
#include "semslam/objects/cooccurrence_crf.h"

namespace semslam::tools {
namespace {

struct CooccurrenceCli {
  std::vector<std::string> maps;
  std::string out;
  double radius_m = objects::CooccurrenceCrfOptions{}.neighbour_radius_m;
  bool quiet = false;
};

Status RunCooccurrence(const CooccurrenceCli& c) {
  if (!(c.radius_m > 0.0)) return InvalidArgument(fmt::format("--radius_m must be > 0, got {}", c.radius_m));
  std::vector<std::vector<objects::ClassifiedObject>> scenes;
  size_t count = 0;
  for (const std::string& path : c.maps) {
    SEMSLAM_ASSIGN_OR_RETURN(const io::ObjectMapFile map, io::ReadObjectMapJson(path));
    std::vector<objects::ClassifiedObject> scene;
    for (const auto& o : map.objects) scene.push_back({o.class_name, o.box.center, {}});
    count += scene.size();
    scenes.push_back(std::move(scene));
  }
  const objects::CooccurrenceTable table = objects::LearnCooccurrence(scenes, c.radius_m);
  SEMSLAM_RETURN_IF_ERROR(objects::WriteCooccurrenceCsv(c.out, table));
  if (!c.quiet)
    fmt::print("dataset cooccurrence: {} objects of {} classes in {} maps, neighbours within {} m -> {}\n", count,
               table.classes.size(), scenes.size(), c.radius_m, c.out);
  return Status::Ok();
}

}  // namespace

void AddCooccurrenceSubcommand(CLI::App& app, const ToolMain& tool, std::function<int()>* run) {
  auto cli = std::make_shared<CooccurrenceCli>();
  auto* sub = app.add_subcommand("cooccurrence",
                                 "learn the object co-occurrence table (class-pair counts of neighbouring objects) "
                                 "of map_objects --cooccurrence from ground-truth object maps (gt_objects.json)");
  sub->add_option("maps", cli->maps, "object maps (objects.json format), one per scene")->required();
  sub->add_option("--out", cli->out, "the table (CSV class_a,class_b,count)")->required();
  sub->add_option("--radius_m", cli->radius_m, "objects whose box centres are this close are neighbours")
      ->capture_default_str();
  *run = [cli, &tool]() {
    cli->quiet = tool.context().quiet;
    return ReportStatus("dataset cooccurrence", RunCooccurrence(*cli));
  };
}

}  // namespace semslam::tools
