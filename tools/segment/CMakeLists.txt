semslam_add_tool(segment SOURCES main.cc DEPS semslam::pipeline)
