# Test support shared by every test executable.
add_library(semslam_test_common INTERFACE)
target_include_directories(semslam_test_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/common)
# Real data lives outside the repository (../shared by default); tests skip with a printed reason
# when it is absent. Override with the SEMSLAM_DATA_DIR / SEMSLAM_MODELS_DIR environment variables.
get_filename_component(SEMSLAM_DEFAULT_SHARED_DIR ${CMAKE_SOURCE_DIR}/../shared ABSOLUTE)
target_compile_definitions(semslam_test_common INTERFACE
  SEMSLAM_DEFAULT_DATA_DIR="${SEMSLAM_DEFAULT_SHARED_DIR}/data"
  SEMSLAM_DEFAULT_MODELS_DIR="${SEMSLAM_DEFAULT_SHARED_DIR}/models"
  SEMSLAM_TEST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  SEMSLAM_TEST_BIN_DIR="${CMAKE_BINARY_DIR}/bin")

# One precompiled header for every test source (GCC): GoogleTest, nlohmann-json and Eigen are most
# of a test file's compile time (association_test.cc: 5.1 s of its 8.6 s of CPU is parsing), and
# the 70 test sources would parse them 70 times. Each test executable reuses this PCH (REUSE_FROM),
# so it is built once; a test file still includes what it uses, so a build without the PCH
# (-DSEMSLAM_TEST_PCH=OFF, or clang) compiles the same sources. Not under clang (the sanitizer
# build): clang rejects a PCH whose -D macros differ from a target's, and the test executables'
# macros differ (fmt's, gflags').
option(SEMSLAM_TEST_PCH "Precompile the test sources' common headers (GCC)" ON)
if(SEMSLAM_TEST_PCH AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_library(semslam_test_pch OBJECT common/test_pch.cc)
  target_link_libraries(semslam_test_pch PRIVATE semslam_test_common GTest::gtest nlohmann_json::nlohmann_json
                                                 Eigen3::Eigen)
  # Compiled as the test executables are (-fPIE, not an object library's -fPIC): GCC ignores a PCH
  # built with other code-generation settings.
  set_target_properties(semslam_test_pch PROPERTIES POSITION_INDEPENDENT_CODE OFF)
  target_compile_options(semslam_test_pch PRIVATE -fPIE)
  semslam_set_warnings(semslam_test_pch)
  semslam_set_test_optimization(semslam_test_pch)
  target_precompile_headers(semslam_test_pch PRIVATE
    <algorithm> <cmath> <cstdint> <filesystem> <fstream> <map> <memory> <optional> <random> <set>
    <sstream> <string> <vector>
    <Eigen/Core> <Eigen/Geometry> <gtest/gtest.h> <nlohmann/json.hpp>)
endif()

file(GLOB semslam_test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS semslam_test_dirs)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
