semslam_add_tool(mvs_depth SOURCES main.cc DEPS semslam::pipeline)
