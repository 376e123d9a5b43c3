#include "options_codec_impl.h"

namespace semslam::pipeline {

SEMSLAM_PIPELINE_OPTIONS_CODEC_IMPL(datasets::OpenOptions)
SEMSLAM_PIPELINE_OPTIONS_CODEC_IMPL(datasets::SummaryOptions)
SEMSLAM_PIPELINE_OPTIONS_CODEC_IMPL(datasets::ConvertOptions)

}  // namespace semslam::pipeline
