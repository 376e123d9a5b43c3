# Object-map metrics of libs/eval (3D detection AP/AR, box errors, CLEAR-MOT, IDF1, jitter) and
# eval_objects' evaluation: target semslam::eval_objects. Needs core + io (object-map codec,
# tables) only: no CGAL, nanoflann, TBB or OpenCV.
set(SEMSLAM_EVAL_OBJECTS_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/src/object_detection_metrics.cc
  ${CMAKE_CURRENT_LIST_DIR}/src/object_tracking_metrics.cc
  ${CMAKE_CURRENT_LIST_DIR}/src/object_eval.cc)
