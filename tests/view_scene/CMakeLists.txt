if(TARGET view_scene)
  semslam_add_test(view_scene_test
    SOURCES view_scene_test.cc
    DEPS semslam::io semslam::io_image nlohmann_json::nlohmann_json fmt::fmt)
  add_dependencies(view_scene_test view_scene)
endif()
