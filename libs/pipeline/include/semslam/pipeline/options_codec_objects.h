// map_objects' options as JSON (options_codec.h's three functions for objects::MapObjectsOptions;
// a header of its own so that only semslam::pipeline_objects, which links libs/objects, sees them).
#pragma once

#include <filesystem>
#include <string>

#include "semslam/core/status.h"
#include "semslam/objects/map_objects.h"

namespace semslam::pipeline {

std::string OptionsToJson(const objects::MapObjectsOptions& options);
Status OptionsFromJson(const std::string& json_text, objects::MapObjectsOptions* options);
Status LoadConfig(const std::filesystem::path& file, objects::MapObjectsOptions* options);

}  // namespace semslam::pipeline
