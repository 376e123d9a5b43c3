#include "options_codec_impl.h"

namespace semslam::pipeline {

SEMSLAM_PIPELINE_OPTIONS_CODEC_IMPL(eval::EvalObjectsOptions)

}  // namespace semslam::pipeline
