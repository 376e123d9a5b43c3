if(TARGET semslam::pipeline_objects)
  semslam_add_tool(map_objects SOURCES main.cc DEPS semslam::pipeline_objects)
endif()
