// Private helper of libs/io: the one bounded YAML file loader (calibration files, label maps).
// yaml-cpp appears only in libs/io's .cc files and this private header.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include <yaml-cpp/yaml.h>

#include "semslam/core/status.h"

namespace semslam::io::internal {

// What differs between the YAML files io reads; the loading steps are the same.
struct BoundedYamlSpec {
  // Named in the size message: "<path>: N bytes is more than <what> may have (1 MiB)".
  std::string what;
  uintmax_t max_bytes = uintmax_t{1} << 20;
  // When non-empty, a missing file is NotFound("<missing_name> <path> does not exist");
  // otherwise ReadFileToString's own message.
  std::string missing_name;
  // OpenCV-style "%YAML:1.0" directives are not YAML 1.2: blank them (keeping line numbers).
  bool blank_opencv_directives = false;
  // Prefixed to yaml-cpp's message in the parse error.
  std::string parse_error_prefix;
};

// Reads `path` (refused above spec.max_bytes, before parsing: yaml-cpp's node tree costs many
// times the text) and parses it; a parse error names the file and line.
Expected<YAML::Node> LoadBoundedYaml(const std::filesystem::path& path, const BoundedYamlSpec& spec);

}  // namespace semslam::io::internal
