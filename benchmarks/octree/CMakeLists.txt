# fuse_octree's insertion against liboctomap's OcTree::insertPointCloud (same points, resolution and
# max range, same run). Needs semslam::occupancy (liboctomap-dev).
if(NOT TARGET semslam::occupancy OR NOT TARGET semslam::datasets)
  message(STATUS "benchmarks/octree: semslam::occupancy (liboctomap-dev) not built; bench_octree skipped")
  return()
endif()
add_executable(bench_octree bench_octree.cc)
target_link_libraries(bench_octree PRIVATE semslam::occupancy semslam::datasets semslam::io octomap octomath fmt::fmt)
semslam_set_warnings(bench_octree)
