// to/from JSON of libs/objects' options and summary (options_json.h's conventions; its own
// header so that only semslam::pipeline_objects includes libs/objects).
#pragma once

#include "options_json.h"
#include "semslam/objects/map_objects.h"

namespace semslam::objects {

SEMSLAM_JSON_DECLARE(ObservationOptions);
SEMSLAM_JSON_DECLARE(BoxFitOptions);
SEMSLAM_JSON_DECLARE(ObjectMapOptions);
SEMSLAM_JSON_DECLARE(TrackerOptions);
SEMSLAM_JSON_DECLARE(MapObjectsOptions);
void to_json(nlohmann::json& j, const MapObjectsSummary& s);

}  // namespace semslam::objects
