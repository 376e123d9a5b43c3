# The bad-input matrix (issue 14): every tool from its command line on broken inputs, under a
# file-size limit, interrupted by signals, run twice into one --out, and run over a previous output.
set(bad_input_tools dataset vio_run fuse_tsdf segment eval_ate eval_completeness)
foreach(t IN LISTS bad_input_tools)
  if(NOT TARGET ${t})
    message(STATUS "tests/reliability: ${t} is not built; bad_input_matrix_test skipped")
    return()
  endif()
endforeach()
semslam_add_test(bad_input_matrix_test SOURCES bad_input_matrix_test.cc DEPS semslam::io_image)
add_dependencies(bad_input_matrix_test ${bad_input_tools})
