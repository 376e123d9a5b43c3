semslam_add_tool(eval_objects SOURCES main.cc DEPS semslam::pipeline)
