# eval_ate speed: association vs the literal associate.py algorithm; eval_ate's whole-process wall
# time on fr2/desk beside parse_trajectories (parses the same two files, nothing else), and time
# and peak memory on a generated 1,000,000-pose pair. Run: BUILD/bin/eval_ate_bench
# (figures and commands: docs/benchmarks.md).
if(NOT TARGET semslam_eval_trajectory OR NOT TARGET eval_ate)
  message(STATUS "eval_ate_bench: skipped (libs/eval or eval_ate not built)")
  return()
endif()
get_filename_component(SEMSLAM_BENCH_SHARED_DIR ${CMAKE_SOURCE_DIR}/../shared ABSOLUTE)

# The floor under eval_ate's whole process: io::ReadTrajectory on the files, in a binary that
# links semslam::io only. BUILD/bin/parse_trajectories FILE...
add_executable(parse_trajectories parse_trajectories.cc)
target_link_libraries(parse_trajectories PRIVATE semslam::io)
semslam_set_warnings(parse_trajectories)

add_executable(eval_ate_bench eval_ate_bench.cc)
target_link_libraries(eval_ate_bench PRIVATE semslam::eval_trajectory semslam::io)
target_compile_definitions(eval_ate_bench PRIVATE
  SEMSLAM_BENCH_DATA_DIR="${SEMSLAM_BENCH_SHARED_DIR}/data"
  SEMSLAM_BENCH_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
add_dependencies(eval_ate_bench eval_ate parse_trajectories)
semslam_set_warnings(eval_ate_bench)
