semslam_add_tool(eval_completeness SOURCES main.cc DEPS semslam::pipeline)
