# The bad-input matrix (issue 14): every tool from its command line on broken inputs, under a
# file-size limit, interrupted by signals, run twice into one --out, and run over a previous output.
set(bad_input_tools dataset vio_run fuse_tsdf segment eval_ate eval_completeness)
foreach(t IN LISTS bad_input_tools)
  if(NOT TARGET ${t})
    message(STATUS "tests/reliability: ${t} is not built; bad_input_matrix_test skipped")
    return()
  endif()
endforeach()
semslam_add_test(bad_input_matrix_test SOURCES bad_input_matrix_test.cc DEPS semslam::io_image nlohmann_json::nlohmann_json)
add_dependencies(bad_input_matrix_test ${bad_input_tools})
# The full-disk cases' LD_PRELOAD module (enospc_shim.cc): write(2) and friends fail with ENOSPC
# past a byte budget, for files under one folder.
add_library(enospc_shim MODULE enospc_shim.cc)
target_link_libraries(enospc_shim PRIVATE ${CMAKE_DL_LIBS})
set_target_properties(enospc_shim PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_dependencies(bad_input_matrix_test enospc_shim)
target_compile_definitions(bad_input_matrix_test PRIVATE SEMSLAM_ENOSPC_SHIM="$<TARGET_FILE:enospc_shim>")
