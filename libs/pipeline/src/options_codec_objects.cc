#include "options_json_objects.h"
#include "options_codec_impl.h"
#include "semslam/pipeline/options_codec_objects.h"

namespace semslam::pipeline {

SEMSLAM_PIPELINE_OPTIONS_CODEC_IMPL(objects::MapObjectsOptions)

}  // namespace semslam::pipeline
