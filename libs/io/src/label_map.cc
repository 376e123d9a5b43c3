// The label-map codec (label_map.h). yaml-cpp stays in this file.
#include "semslam/io/label_map.h"

#include <algorithm>
#include <cctype>
#include <system_error>
#include <unordered_map>

#include <yaml-cpp/yaml.h>

#include "semslam/core/file_util.h"
#include "yaml_file.h"

namespace semslam::io {
namespace fs = std::filesystem;

namespace {

Expected<YAML::Node> LoadLabelMapYaml(const fs::path& path) {
  internal::BoundedYamlSpec spec;
  spec.what = "a label map";
  spec.missing_name = "label map";
  return internal::LoadBoundedYaml(path, spec);
}

}  // namespace

Expected<LabelMapFile> ReadLabelMap(const fs::path& path) {
  SEMSLAM_ASSIGN_OR_RETURN(const YAML::Node root, LoadLabelMapYaml(path));
  LabelMapFile map;
  map.source_name = path.string();
  if (!root.IsMap())
    return ParseError(path.string(), 0, "expected a map 'source class name: target class name' (docs/labels.md)");
  for (const auto& kv : root) {
    const long line = kv.first.Mark().line + 1;
    if (!kv.first.IsScalar()) return ParseError(path.string(), line, "keys must be source class names");
    const std::string key = kv.first.Scalar();
    if (!kv.second.IsScalar())
      return ParseError(path.string(), line, "value of '" + key + "' must be a target class name");
    LabelMapEntry e{key, kv.second.Scalar(), kv.second.Mark().line + 1};
    if (key == "default") {
      map.fallback = e;
    } else {
      map.entries.push_back(std::move(e));
    }
  }
  return map;
}

Expected<std::vector<std::optional<uint16_t>>> ResolveLabelMap(const LabelMapFile& map,
                                                               const std::vector<std::string>& source_names,
                                                               const LabelSet& target,
                                                               const std::string& target_description,
                                                               std::optional<uint16_t> unmapped) {
  auto lookup = [&](const LabelMapEntry& e) -> Expected<uint16_t> {
    const LabelInfo* info = target.FindByName(e.target);
    if (info == nullptr)
      return ParseError(map.source_name, e.line, "'" + e.target + "' is not a class of " + target_description);
    return info->id;
  };
  std::optional<uint16_t> fallback = unmapped;
  if (map.fallback) {
    SEMSLAM_ASSIGN_OR_RETURN(fallback, lookup(*map.fallback));
  }
  std::vector<std::optional<uint16_t>> out(source_names.size(), fallback);
  std::unordered_map<std::string, std::vector<size_t>> index_of;
  for (size_t i = 0; i < source_names.size(); ++i)
    if (!source_names[i].empty()) index_of[source_names[i]].push_back(i);
  for (const LabelMapEntry& e : map.entries) {
    SEMSLAM_ASSIGN_OR_RETURN(const uint16_t id, lookup(e));
    if (const auto it = index_of.find(e.source); it != index_of.end())
      for (size_t i : it->second) out[i] = id;
  }
  return out;
}

std::vector<std::string> NamesById(const LabelSet& set) {
  uint16_t max_id = 0;
  for (const LabelInfo& l : set.labels()) max_id = std::max(max_id, l.id);
  std::vector<std::string> names(set.size() == 0 ? 0 : size_t{max_id} + 1);
  for (const LabelInfo& l : set.labels()) names[l.id] = l.name;
  return names;
}

bool IsYamlLabelMap(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".yaml" || ext == ".yml";
}

}  // namespace semslam::io
