// The label-map codec: one format for every tool that maps class ids of one label set into
// another (segment's model configs `label_map:`, eval_completeness --rec_label_map /
// --gt_label_map). A label map is a YAML file (configs/label_maps/*.yaml, docs/labels.md) of
// "source class name: target class name" lines, plus `default: target name` for the source classes
// not listed:
//
//   default: other_object
//   diningtable: table
//   dining table: table       # several source names may map to one target
//
// Names, not ids, so the file does not depend on how either side numbers its classes; ids come
// from the label sets it is resolved against (ResolveLabelMap).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "semslam/core/label_set.h"
#include "semslam/core/status.h"

namespace semslam::io {

struct LabelMapEntry {
  std::string source;  // source class name
  std::string target;  // target class name
  long line = 0;       // 1-based line in the file
};

struct LabelMapFile {
  std::string source_name;              // the file, for messages
  std::vector<LabelMapEntry> entries;   // in file order, without `default`
  std::optional<LabelMapEntry> fallback;  // the `default:` entry (source "default")
};

// Reads a label map. Errors (naming the file and line): missing file, more than 1 MiB, not YAML,
// not a map, a key or value that is not a scalar name.
Expected<LabelMapFile> ReadLabelMap(const std::filesystem::path& path);

// Target id per source id, resolved by name. `source_names[i]` names source id i (a model's class
// list, or a label set's names via NamesById). Listed classes take their target, the others the
// `default` target, else `unmapped` (nullopt without one). A target name that is not in `target`
// is an error naming the file, the line and `target_description` (e.g. "the indoor label set
// (docs/labels.md)"). Source names the map lists but `source_names` lacks are ignored (a map may
// cover several naming conventions, e.g. darknet and official COCO names).
Expected<std::vector<std::optional<uint16_t>>> ResolveLabelMap(const LabelMapFile& map,
                                                               const std::vector<std::string>& source_names,
                                                               const LabelSet& target,
                                                               const std::string& target_description,
                                                               std::optional<uint16_t> unmapped = std::nullopt);

// Names indexed by id (ids without a label get ""), so a label set can be a source.
std::vector<std::string> NamesById(const LabelSet& set);

// Whether `path` names a YAML label map (.yaml / .yml) rather than the deprecated CSV of ids.
bool IsYamlLabelMap(const std::filesystem::path& path);

}  // namespace semslam::io
