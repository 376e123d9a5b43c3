# libs/objects: the object map (issue 19): observations from instance masks and depth (PCL
# outlier removal and voxel grid), association by S = M / N (a hashed grid per object) and the Hungarian
# method, recursive Bayes class distributions, gravity-aligned boxes, an AB3DMOT-style Kalman box
# tracker, and RunMapObjects (the map_objects tool's library call). PCL stays in the .cc files
# (PRIVATE).
find_package(PCL QUIET COMPONENTS common filters kdtree search)
if(NOT PCL_FOUND)
  message(STATUS "objects: PCL (libpcl-dev) not found; libs/objects and map_objects skipped")
  return()
endif()
semslam_add_library(objects
  SOURCES src/observation.cc src/box_fit.cc src/association.cc src/object_map.cc src/tracker.cc
          src/map_objects.cc src/cooccurrence_crf.cc src/support.cc
  PUBLIC_DEPS semslam::core
  PRIVATE_DEPS semslam::io semslam::mapping_pipeline fmt::fmt ${PCL_LIBRARIES})
target_include_directories(semslam_objects SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
# PCL's headers are parsed only by observation.cc: it compiles alone, outside the unity batch.
set_source_files_properties(src/observation.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
