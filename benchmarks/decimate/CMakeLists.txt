# Label-preserving decimation (mapping::DecimateMesh, OpenMesh) against Open3D 0.16's
# SimplifyQuadricDecimation on the same mesh in the same run. The peer is optional (Debian
# libopen3d-dev, scripts/deps-bench.txt): without it the benchmark is skipped with a message.
if(NOT TARGET semslam::mapping OR NOT TARGET semslam::eval_reconstruction)
  return()
endif()
find_package(Open3D QUIET)
if(NOT Open3D_FOUND)
  message(STATUS "benchmarks/decimate: Open3D not found (apt-get install libopen3d-dev); bench_decimate skipped")
  return()
endif()
add_executable(bench_decimate bench_decimate.cc)
target_link_libraries(bench_decimate PRIVATE semslam::mapping semslam::io semslam::eval_reconstruction Open3D::Open3D fmt::fmt)
semslam_set_warnings(bench_decimate)
