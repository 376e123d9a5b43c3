# Object-map association + update per keyframe with 50 objects in the map (issue 19: < 20 ms on one
# core), against the peer that rebuilds each matched object's kd-tree (nanoflann) from its whole cloud.
if(NOT TARGET semslam::objects)
  return()
endif()
find_package(nanoflann QUIET)
if(nanoflann_FOUND)  # the peer's kd-tree
  add_executable(bench_object_map bench_object_map.cc)
  target_link_libraries(bench_object_map PRIVATE semslam::objects nanoflann::nanoflann)
  semslam_set_warnings(bench_object_map)
else()
  message(STATUS "bench_object_map: nanoflann not found, skipped")
endif()
if(TARGET semslam::datasets)
  add_executable(measure_map_objects measure_map_objects.cc)
  target_link_libraries(measure_map_objects PRIVATE semslam::objects semslam::datasets semslam::io)
  semslam_set_warnings(measure_map_objects)
endif()
