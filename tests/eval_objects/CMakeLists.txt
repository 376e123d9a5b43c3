# Tests of libs/eval's object metrics and of the eval_objects tool.
if(NOT TARGET semslam_eval_objects)
  return()
endif()
semslam_add_test(eval_object_metrics_test SOURCES object_metrics_test.cc DEPS semslam::eval_objects)
