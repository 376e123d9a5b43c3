# eval_completeness speed: 1M reconstruction points against a 1M-triangle GT mesh (CGAL AABB
# tree), with a brute-force reference on a subsample, and nanoflann vs PCL's kd-tree for the
# cloud-to-cloud path. PCL is optional: without it only the brute-force peer is printed.
if(NOT TARGET semslam::eval_reconstruction)
  return()
endif()
add_executable(bench_eval_completeness bench_eval_completeness.cc)
target_include_directories(bench_eval_completeness PRIVATE ${CMAKE_SOURCE_DIR}/tests/eval_reconstruction)
target_link_libraries(bench_eval_completeness PRIVATE semslam::eval_reconstruction TBB::tbb)
semslam_set_warnings(bench_eval_completeness)
find_package(PCL QUIET COMPONENTS common kdtree)
if(PCL_FOUND)
  target_compile_definitions(bench_eval_completeness PRIVATE SEMSLAM_BENCH_HAVE_PCL=1)
  target_include_directories(bench_eval_completeness SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(bench_eval_completeness PRIVATE ${PCL_LIBRARIES})
else()
  message(STATUS "bench_eval_completeness: PCL not found, the PCL kd-tree peer is skipped")
endif()
