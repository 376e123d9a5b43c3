semslam_add_tool(vio_run SOURCES main.cc DEPS semslam::pipeline)
