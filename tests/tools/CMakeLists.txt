# End-to-end contracts every tool shares (--config, run.json, deprecated flag spellings).
set(contract_tools dataset vio_run fuse_tsdf segment eval_ate eval_completeness)
set(have_contract_tools TRUE)
foreach(t IN LISTS contract_tools)
  if(NOT TARGET ${t})
    set(have_contract_tools FALSE)
  endif()
endforeach()
if(have_contract_tools)
  semslam_add_test(tool_contract_test SOURCES tool_contract_test.cc DEPS nlohmann_json::nlohmann_json)
  add_dependencies(tool_contract_test ${contract_tools})
  foreach(optional_tool fuse_octree map_objects eval_objects)  # built when their libraries are installed
    if(TARGET ${optional_tool})
      add_dependencies(tool_contract_test ${optional_tool})
    endif()
  endforeach()
endif()

# The --compare / --baseline / --max_regression gates of eval_completeness, eval_objects and
# mvs_depth (pipeline/compare_runs.h; eval_ate's is in eval_ate_outputs_test).
if(TARGET eval_completeness AND TARGET eval_objects AND TARGET semslam_eval_depth)
  semslam_add_test(compare_gate_cli_test SOURCES compare_gate_cli_test.cc
                   DEPS semslam::io semslam_eval_depth nlohmann_json::nlohmann_json)
  add_dependencies(compare_gate_cli_test eval_completeness eval_objects)
  if(TARGET mvs_depth)
    add_dependencies(compare_gate_cli_test mvs_depth)
  endif()
endif()

# Tests of the repository's scripts (python3 standard library only).
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_Interpreter_FOUND)
  message(STATUS "tests/tools: python3 not found; script tests skipped")
  return()
endif()

# The function-length scanner itself, on a fixture C++ file.
add_test(NAME longest_functions_scanner
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/longest_functions_test.py)
set_tests_properties(longest_functions_scanner PROPERTIES LABELS unit)

# Lint: no function in libs/ longer than 120 lines (scripts/longest_functions.py). Enforced; configure
# with -DSEMSLAM_ENFORCE_FUNCTION_LENGTH=OFF to skip it while a split is under way.
option(SEMSLAM_ENFORCE_FUNCTION_LENGTH "Run the lint test that fails on functions over 120 lines in libs/" ON)
add_test(NAME longest_functions_libs
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/longest_functions.py --max-lines 120
                 ${CMAKE_SOURCE_DIR}/libs)
set_tests_properties(longest_functions_libs PROPERTIES LABELS lint)
if(NOT SEMSLAM_ENFORCE_FUNCTION_LENGTH)
  set_tests_properties(longest_functions_libs PROPERTIES DISABLED TRUE)
endif()

# eval_ate reads trajectories (and a dataset folder's ground truth) without image codecs: its
# binary must not load OpenCV (nor, through it, GDAL, HDF5, ...). Linux only (ldd).
if(TARGET eval_ate AND CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_test(NAME eval_ate_links_no_opencv
           COMMAND sh -c "ldd \"$1\" > /dev/null && ! ldd \"$1\" | grep -i opencv" sh $<TARGET_FILE:eval_ate>)
  set_tests_properties(eval_ate_links_no_opencv PROPERTIES LABELS unit)
endif()
