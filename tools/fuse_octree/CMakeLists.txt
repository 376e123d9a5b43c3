if(TARGET semslam::pipeline_octree)
  semslam_add_tool(fuse_octree SOURCES main.cc DEPS semslam::pipeline_octree)
endif()
