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

# Lint: no function in libs/ longer than 120 lines. Not enforced yet (DISABLED) while the splits of
# the remaining long functions land; configure with -DSEMSLAM_ENFORCE_FUNCTION_LENGTH=ON to run it.
option(SEMSLAM_ENFORCE_FUNCTION_LENGTH "Run the lint test that fails on functions over 120 lines in libs/" OFF)
add_test(NAME longest_functions_libs
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/longest_functions.py --max-lines 120
                 ${CMAKE_SOURCE_DIR}/libs)
set_tests_properties(longest_functions_libs PROPERTIES LABELS lint)
if(NOT SEMSLAM_ENFORCE_FUNCTION_LENGTH)
  set_tests_properties(longest_functions_libs PROPERTIES DISABLED TRUE)
endif()
