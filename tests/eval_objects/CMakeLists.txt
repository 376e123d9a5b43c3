# Tests of libs/eval's object metrics and of the eval_objects tool.
if(NOT TARGET semslam_eval_objects)
  return()
endif()
semslam_add_test(eval_object_metrics_test SOURCES object_metrics_test.cc DEPS semslam::eval_objects)
if(TARGET eval_objects)
  semslam_add_test(eval_objects_cli_test SOURCES eval_objects_cli_test.cc
                   DEPS semslam::eval_objects semslam::io nlohmann_json::nlohmann_json)
  add_dependencies(eval_objects_cli_test eval_objects)
endif()
# eval_objects reads JSON and text only: its binary must not load OpenCV (as eval_ate). Linux only.
if(TARGET eval_objects AND CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_test(NAME eval_objects_links_no_opencv
           COMMAND sh -c "ldd \"$1\" > /dev/null && ! ldd \"$1\" | grep -i opencv" sh $<TARGET_FILE:eval_objects>)
  set_tests_properties(eval_objects_links_no_opencv PROPERTIES LABELS unit)
endif()
