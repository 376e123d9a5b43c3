# fuse_tsdf benchmarks. The peer (Open3D 0.16, Debian libopen3d-dev, listed in scripts/deps-bench.txt)
# is optional: without it the peer benchmark is skipped with a message.

# The docs picture of a fused mesh, drawn by synth::RenderMesh (no peer needed).
if(TARGET semslam::synth)
  add_executable(render_mesh_png render_mesh_png.cc)
  target_link_libraries(render_mesh_png PRIVATE semslam::synth semslam::io semslam::io_image opencv_core opencv_imgproc)
  semslam_set_warnings(render_mesh_png)
endif()

if(NOT TARGET semslam::mapping_pipeline)
  message(STATUS "benchmarks/fuse_tsdf: semslam::mapping_pipeline not built; skipped")
  return()
endif()

find_package(Open3D QUIET)
if(NOT Open3D_FOUND)
  message(STATUS "benchmarks/fuse_tsdf: Open3D not found (apt-get install libopen3d-dev, scripts/deps-bench.txt); "
                 "peer benchmark bench_fuse_tsdf skipped")
  return()
endif()
add_executable(bench_fuse_tsdf bench_fuse_tsdf.cc)
target_link_libraries(bench_fuse_tsdf PRIVATE semslam::mapping_pipeline Open3D::Open3D fmt::fmt)
