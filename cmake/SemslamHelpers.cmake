# Helpers shared by every CMakeLists in the tree.

# Warnings for semslam's own targets only (never global flags, never -march=native).
function(semslam_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wno-unused-parameter)
endfunction()

# Executables record a shared library (DT_NEEDED) only when one of their objects uses it. Static
# archives already contribute only the objects used, but CMake's link line still names every
# shared library of every dependency (OpenCV's imgcodecs pulls GDAL, HDF5, poppler, ...: 144
# libraries, 0.16 s of start-up); with --as-needed a tool that uses no image code loads none of them.
# Debian's GCC passes --as-needed by default; this makes it explicit for every toolchain.
function(semslam_link_as_needed target)
  target_link_options(${target} PRIVATE "LINKER:--as-needed")
endfunction()

# Unity builds (SEMSLAM_UNITY, default ON): a library compiles as batches of up to 16 of its sources,
# one translation unit each. The same header templates (Eigen, fmt, spdlog, nlohmann-json) are then
# parsed, instantiated and optimised once per batch instead of once per source, which is most of a
# clean build's time (CI's 40 min budget on 2 cores holds two full builds). Hence every file-local
# name in a library must be unique within its layer. A library whose objects must stay apart in its
# archive (libs/pipeline: one tool must not link another tool's dependencies) names its batches
# with the source property UNITY_GROUP instead (UNITY_BUILD_MODE GROUP). -DSEMSLAM_UNITY=OFF gives
# one object per source, for quicker incremental rebuilds while editing one file.
option(SEMSLAM_UNITY "Compile libraries as unity batches (faster clean builds)" ON)
function(semslam_set_unity target)
  if(SEMSLAM_UNITY)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 16)
  endif()
endfunction()

# semslam_unity_group(<target> <group> <stem>...): src/<stem>.cc of <target> form the named batch
# (call in the target's CMakeLists; sources in no group compile one by one).
function(semslam_unity_group target group)
  if(SEMSLAM_UNITY)
    set_target_properties(${target} PROPERTIES UNITY_BUILD_MODE GROUP)
    foreach(stem IN LISTS ARGN)
      set_source_files_properties(src/${stem}.cc PROPERTIES UNITY_GROUP ${group})
    endforeach()
  endif()
endfunction()

# semslam_add_library(<layer> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Creates target semslam_<layer> with alias semslam::<layer>; public headers live in
# libs/<layer>/include/semslam/<layer>/.
function(semslam_add_library layer)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(semslam_${layer} ${ARG_SOURCES})
  add_library(semslam::${layer} ALIAS semslam_${layer})
  target_include_directories(semslam_${layer} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
  target_link_libraries(semslam_${layer} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  semslam_set_warnings(semslam_${layer})
  semslam_set_unity(semslam_${layer})
endfunction()

# semslam_add_tool(<name> SOURCES ... DEPS ...): a thin main in BUILD/bin/<name>.
function(semslam_add_tool name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} semslam_tool_common)
  semslam_link_as_needed(${name})
  semslam_set_warnings(${name})
endfunction()

# Test code is optimised for build time; the code under test is compiled as the build type says.
# A test executable's own sources are -O1 in a Release build (-O3 costs ~30% more compile time in
# GoogleTest-heavy files and buys nothing there) and -O0 under the sanitizers (clang's ASan + UBSan
# instrumentation at -O1 doubles their compile time). The libraries they link keep -O3 (Release)
# or -O1 (sanitizers), so the tests exercise the code the tools run. Later flags win, and target
# options follow CMAKE_CXX_FLAGS_<CONFIG> and add_compile_options on the command line.
function(semslam_set_test_optimization target)
  if(SEMSLAM_SANITIZE)
    target_compile_options(${target} PRIVATE -O0)
  elseif(CMAKE_BUILD_TYPE STREQUAL "Release")
    target_compile_options(${target} PRIVATE -O1)
  endif()
endfunction()

# semslam_add_test(<name> SOURCES ... DEPS ... [LABELS ...])
# One GoogleTest executable; each TEST becomes a CTest test carrying LABELS.
# Tests that read ../shared/data carry the label "realdata" and GTEST_SKIP with a reason
# when the folder is absent (see tests/common/test_paths.h).
function(semslam_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} semslam_test_common GTest::gtest_main GTest::gmock)
  semslam_link_as_needed(${name})
  semslam_set_warnings(${name})
  semslam_set_test_optimization(${name})
  semslam_set_unity(${name})
  if(TARGET semslam_test_pch)
    target_precompile_headers(${name} REUSE_FROM semslam_test_pch)
  endif()
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  # gtest_discover_tests flattens list-valued properties, so each list element is passed with
  # its own keyword (LABELS unit LABELS realdata), which the generated script accumulates.
  set(labels unit ${ARG_LABELS})
  string(REPLACE ";" ";LABELS;" labels_props "${labels}")
  gtest_discover_tests(${name}
    DISCOVERY_MODE PRE_TEST
    DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "${labels_props}"
               ENVIRONMENT "SEMSLAM_BIN_DIR=${CMAKE_BINARY_DIR}/bin"
               ENVIRONMENT "SEMSLAM_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endfunction()
