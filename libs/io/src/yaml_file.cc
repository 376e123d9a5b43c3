#include "yaml_file.h"

#include <sstream>
#include <system_error>

#include "semslam/core/file_util.h"

namespace semslam::io::internal {
namespace fs = std::filesystem;

namespace {

std::string YamlFileBlankDirectives(const std::string& text) {
  std::string cleaned;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("%YAML", 0) == 0) line = "#" + line;
    cleaned += line + "\n";
  }
  return cleaned;
}

}  // namespace

Expected<YAML::Node> LoadBoundedYaml(const fs::path& path, const BoundedYamlSpec& spec) {
  std::error_code ec;
  if (!spec.missing_name.empty() && !fs::exists(path, ec))
    return NotFound(spec.missing_name + " " + path.string() + " does not exist");
  const uintmax_t size = fs::file_size(path, ec);
  const std::string limit = spec.what + " may have (" + std::to_string(spec.max_bytes >> 20) + " MiB)";
  if (!ec && size > spec.max_bytes)
    return InvalidArgument(path.string() + ": " + std::to_string(size) + " bytes is more than " + limit);
  SEMSLAM_ASSIGN_OR_RETURN(std::string text, ReadFileToString(path));
  if (text.size() > spec.max_bytes) return InvalidArgument(path.string() + ": more than " + limit);
  if (spec.blank_opencv_directives) text = YamlFileBlankDirectives(text);
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return ParseError(path.string(), e.mark.line >= 0 ? e.mark.line + 1 : 0, spec.parse_error_prefix + e.msg);
  }
}

}  // namespace semslam::io::internal
