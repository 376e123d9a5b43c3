// --config loading (private to libs/pipeline): a YAML or JSON file read into JSON with the JSON of
// the options being loaded as its schema, so that keys are the options' own field names (the same
// as run.json's "options": a run.json's options block is a valid --config), unknown keys and
// values of the wrong type are errors naming the file, the line and the key, and CLI flags parsed
// afterwards override what the file set.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "json_util.h"
#include "semslam/core/status.h"

namespace semslam::pipeline {

// Reads `file` (YAML, or JSON, which yaml-cpp reads as YAML flow style) into JSON. Every key must
// exist in `schema` (recursively for objects) and every value must have the schema's type:
// booleans, numbers (integers where the schema holds an integer, non-negative where it holds an
// unsigned one), strings, arrays (elements typed by the schema's first element) and objects. A
// null in the schema (an unset optional) takes any scalar.
Expected<nlohmann::json> ReadConfigFile(const std::filesystem::path& file, const nlohmann::json& schema);

// The same for text (YAML or JSON); `source` names it in errors.
Expected<nlohmann::json> ReadConfigText(const std::string& text, const std::string& source,
                                        const nlohmann::json& schema);

// Writes every value of `patch` into `target` (objects merged key by key; anything else replaced).
void MergeConfig(const nlohmann::json& patch, nlohmann::json* target);

// Loads `file` over *options: options keep their values for keys the file does not name.
// Merges `patch` (already checked against the options' schema) into *options.
template <typename Options>
Status ApplyConfig(const nlohmann::json& patch, const std::string& source, Options* options) {
  nlohmann::json current = *options;
  MergeConfig(patch, &current);
  try {
    *options = current.get<Options>();
  } catch (const std::exception& e) {
    return ParseError(source, 0, e.what());
  }
  return Status::Ok();
}

template <typename Options>
Status LoadConfigInto(const std::filesystem::path& file, Options* options) {
  SEMSLAM_ASSIGN_OR_RETURN(const nlohmann::json patch, ReadConfigFile(file, nlohmann::json(*options)));
  return ApplyConfig(patch, file.string(), options);
}

template <typename Options>
Status LoadConfigText(const std::string& text, const std::string& source, Options* options) {
  SEMSLAM_ASSIGN_OR_RETURN(const nlohmann::json patch, ReadConfigText(text, source, nlohmann::json(*options)));
  return ApplyConfig(patch, source, options);
}

}  // namespace semslam::pipeline
