#include "config_loader.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include <yaml-cpp/yaml.h>

namespace semslam::pipeline {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Reader {
  std::string file;

  Status Error(const YAML::Node& node, const std::string& key, const std::string& what) const {
    return ParseError(file, node.Mark().line + 1, (key.empty() ? "" : "option '" + key + "': ") + what);
  }

  static std::string Child(const std::string& key, const std::string& name) {
    return key.empty() ? name : key + "." + name;
  }

  Expected<json> Bool(const YAML::Node& node, const std::string& key) const {
    const std::string& s = node.Scalar();
    if (s == "true" || s == "True" || s == "TRUE") return json(true);
    if (s == "false" || s == "False" || s == "FALSE") return json(false);
    return Error(node, key, "expected true or false, found '" + s + "'");
  }

  Expected<json> Number(const YAML::Node& node, const std::string& key, const json& schema) const {
    const std::string& s = node.Scalar();
    if (s.empty()) return Error(node, key, "expected a number, found an empty value");
    const char* begin = s.c_str();
    char* end = nullptr;
    if (schema.is_number_integer()) {
      errno = 0;
      const long long v = std::strtoll(begin, &end, 10);
      if (end == begin + s.size() && errno == 0) {
        if (schema.is_number_unsigned() && v < 0)
          return Error(node, key, "expected a non-negative whole number, found " + s);
        if (schema.is_number_unsigned()) return json(static_cast<unsigned long long>(v));
        return json(static_cast<long long>(v));
      }
      errno = 0;
      static_cast<void>(std::strtod(begin, &end));
      if (end == begin + s.size() && errno == 0)
        return Error(node, key, "expected a whole number, found " + s);
      return Error(node, key, "expected a whole number, found '" + s + "'");
    }
    errno = 0;
    const double d = std::strtod(begin, &end);
    if (end != begin + s.size() || (errno == ERANGE && std::abs(d) > 1.0))
      return Error(node, key, "expected a number, found '" + s + "'");
    if (d != d || std::abs(d) == std::numeric_limits<double>::infinity())
      return Error(node, key, "expected a finite number, found '" + s + "'");
    return json(d);
  }

  // A scalar whose type the schema does not say (an unset optional): number, boolean or string.
  static json Untyped(const YAML::Node& node) {
    const std::string& s = node.Scalar();
    if (node.Tag() != "!") {
      if (s == "true" || s == "false") return json(s == "true");
      if (s == "null" || s == "~" || s.empty()) return json(nullptr);
      char* end = nullptr;
      errno = 0;
      const long long v = std::strtoll(s.c_str(), &end, 10);
      if (end == s.c_str() + s.size() && errno == 0) return json(v);
      const double d = std::strtod(s.c_str(), &end);
      if (end == s.c_str() + s.size() && d == d) return json(d);
    }
    return json(s);
  }

  Expected<json> Value(const YAML::Node& node, const std::string& key, const json& schema) const {
    if (schema.is_object()) {
      if (!node.IsMap()) return Error(node, key, "expected a mapping of options");
      json out = json::object();
      for (const auto& item : node) {
        const std::string name = item.first.as<std::string>();
        const std::string child = Child(key, name);
        const auto it = schema.find(name);
        if (it == schema.end()) {
          std::string known;
          for (const auto& [k, v] : schema.items()) known += (known.empty() ? "" : ", ") + k;
          return Error(item.first, "", "unknown option '" + child + "' (known" + (key.empty() ? "" : " in " + key) +
                                           ": " + known + ")");
        }
        SEMSLAM_ASSIGN_OR_RETURN(out[name], Value(item.second, child, *it));
      }
      return out;
    }
    if (schema.is_array()) {
      if (!node.IsSequence()) return Error(node, key, "expected a list");
      const json element = schema.empty() ? json(nullptr) : schema.front();
      json out = json::array();
      for (const auto& item : node) {
        SEMSLAM_ASSIGN_OR_RETURN(json v, Value(item, key + "[]", element));
        out.push_back(std::move(v));
      }
      return out;
    }
    if (node.IsNull()) {
      if (schema.is_null()) return json(nullptr);
      return Error(node, key, "expected a value, found nothing");
    }
    if (!node.IsScalar()) return Error(node, key, "expected a single value, found a list or mapping");
    if (schema.is_boolean()) return Bool(node, key);
    if (schema.is_number()) return Number(node, key, schema);
    if (schema.is_string()) return json(node.Scalar());
    return Untyped(node);
  }
};

}  // namespace

Expected<nlohmann::json> ReadConfigText(const std::string& text, const std::string& source,
                                        const nlohmann::json& schema) {
  const Reader reader{source};
  try {
    const YAML::Node root = YAML::Load(text);
    if (root.IsNull()) return nlohmann::json::object();
    return reader.Value(root, "", schema);
  } catch (const YAML::Exception& e) {
    return ParseError(source, e.mark.line + 1, e.msg);
  }
}

Expected<nlohmann::json> ReadConfigFile(const fs::path& file, const nlohmann::json& schema) {
  std::error_code ec;
  if (!fs::exists(file, ec)) return NotFound(file.string() + ": config file not found");
  if (!fs::is_regular_file(file, ec)) return InvalidArgument(file.string() + ": config is not a regular file");
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) return IoError(file.string() + ": cannot read the config file");
  return ReadConfigText(text.str(), file.string(), schema);
}

void MergeConfig(const nlohmann::json& patch, nlohmann::json* target) {
  if (patch.is_object() && target->is_object()) {
    for (const auto& [key, value] : patch.items()) MergeConfig(value, &(*target)[key]);
    return;
  }
  *target = patch;
}

}  // namespace semslam::pipeline
