# Benchmarks: plain executables (a main that prints its measurements and the peer's from the same
# run; no benchmark framework) and pipeline comparisons against peers. Figures and the commands
# that produced them: docs/benchmarks.md. Each subfolder with a CMakeLists.txt is added; peers
# (Open3D, PCL) are optional and a benchmark that needs a missing peer is skipped with a
# configure-time message.
# Like tools and tests (cmake/SemslamHelpers.cmake), benchmarks record only the shared libraries
# they use, so start-up times match the tools'.
add_link_options(LINKER:--as-needed)
file(GLOB semslam_bench_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS semslam_bench_dirs)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
