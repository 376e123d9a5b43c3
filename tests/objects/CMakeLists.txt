if(NOT TARGET semslam::objects)
  return()
endif()
semslam_add_test(objects_test SOURCES objects_test.cc DEPS semslam::objects)
semslam_add_test(cooccurrence_crf_test SOURCES cooccurrence_crf_test.cc DEPS semslam::objects)
if(TARGET semslam::synth AND TARGET map_objects)
  semslam_add_test(map_objects_test
    SOURCES map_objects_test.cc
    DEPS semslam::objects semslam::synth semslam::io semslam::datasets nlohmann_json::nlohmann_json)
  add_dependencies(map_objects_test map_objects)
endif()
