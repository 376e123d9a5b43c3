#include "options_codec_impl.h"

namespace semslam::pipeline {

SEMSLAM_PIPELINE_OPTIONS_CODEC_IMPL(eval::EvalAteOptions)
SEMSLAM_PIPELINE_OPTIONS_CODEC_IMPL(eval::CompareOptions)
SEMSLAM_PIPELINE_OPTIONS_CODEC_IMPL(eval::EvalCompletenessOptions)

}  // namespace semslam::pipeline
