# libs/eval depends on core and io only, so it can score any method's output. Two targets share
# this layer's folder (headers in include/semslam/eval/), each with its own source list:
#   semslam::eval_trajectory      trajectory_sources.cmake: ATE/RPE/KITTI/rpg, alignment, reports
#   semslam::eval_reconstruction  reconstruction_sources.cmake: accuracy/completeness/F-score/semantics
#   semslam::eval_depth           depth_sources.cmake: depth-map metrics (mvs_depth)
#   semslam::eval_objects         objects_sources.cmake: object-map AP/AR, CLEAR-MOT, IDF1 (eval_objects)
# so CGAL/nanoflann/TBB (compile flags and libraries) never reach the trajectory metrics nor
# anything linking them (eval_ate). semslam::eval links both, for code that uses both kinds.
include(${CMAKE_CURRENT_SOURCE_DIR}/trajectory_sources.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/reconstruction_sources.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/depth_sources.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/objects_sources.cmake OPTIONAL)
set(semslam_eval_parts "")
if(SEMSLAM_EVAL_TRAJECTORY_SOURCES)
  semslam_add_library(eval_trajectory
    SOURCES ${SEMSLAM_EVAL_TRAJECTORY_SOURCES}
    PUBLIC_DEPS semslam::core semslam::io
    PRIVATE_DEPS ${SEMSLAM_EVAL_TRAJECTORY_PRIVATE_DEPS})
  list(APPEND semslam_eval_parts semslam::eval_trajectory)
endif()
if(SEMSLAM_EVAL_RECONSTRUCTION_SOURCES)
  semslam_add_library(eval_reconstruction
    SOURCES ${SEMSLAM_EVAL_RECONSTRUCTION_SOURCES}
    PUBLIC_DEPS semslam::core semslam::io
    PRIVATE_DEPS ${SEMSLAM_EVAL_RECONSTRUCTION_PRIVATE_DEPS})
  list(APPEND semslam_eval_parts semslam::eval_reconstruction)
endif()
if(SEMSLAM_EVAL_DEPTH_SOURCES)
  semslam_add_library(eval_depth
    SOURCES ${SEMSLAM_EVAL_DEPTH_SOURCES}
    PUBLIC_DEPS semslam::core semslam::io)
  list(APPEND semslam_eval_parts semslam::eval_depth)
endif()
if(SEMSLAM_EVAL_OBJECTS_SOURCES)
  semslam_add_library(eval_objects
    SOURCES ${SEMSLAM_EVAL_OBJECTS_SOURCES}
    PUBLIC_DEPS semslam::core semslam::io)
  list(APPEND semslam_eval_parts semslam::eval_objects)
endif()
if(NOT semslam_eval_parts)
  return()
endif()
add_library(semslam_eval INTERFACE)
add_library(semslam::eval ALIAS semslam_eval)
target_link_libraries(semslam_eval INTERFACE ${semslam_eval_parts})
