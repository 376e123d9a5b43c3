semslam_add_tool(semantic_map SOURCES main.cc DEPS semslam::pipeline)
