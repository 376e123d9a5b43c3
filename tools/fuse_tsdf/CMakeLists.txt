semslam_add_tool(fuse_tsdf SOURCES main.cc DEPS semslam::pipeline)
