cmake_minimum_required(VERSION 3.22)
project(semslam VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(SEMSLAM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SEMSLAM_BUILD_BENCHMARKS "Build benchmarks (peers such as Open3D are optional)" ON)

# Linker: lld where installed (scripts/deps.txt lists it). It links an executable in about a tenth
# of GNU ld's CPU time (pipeline_test: 0.13 s against 1.5 s), and a build links ~140 of them.
option(SEMSLAM_USE_LLD "Link with lld when the compiler can use it" ON)
if(SEMSLAM_USE_LLD)
  include(CheckLinkerFlag)
  check_linker_flag(CXX "-fuse-ld=lld" SEMSLAM_HAVE_LLD)
  if(SEMSLAM_HAVE_LLD)
    add_link_options(-fuse-ld=lld)
  endif()
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SemslamHelpers)
include(SemslamDependencies)
include(SemslamSanitizers)
include(${CMAKE_CURRENT_SOURCE_DIR}/datasets.cmake OPTIONAL)

# Layers, bottom to top (see docs/architecture.md). A layer is built when its folder exists.
set(SEMSLAM_LAYERS core io datasets synth mapping mvs segmentation objects vio eval pipeline)
foreach(layer IN LISTS SEMSLAM_LAYERS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/libs/${layer}/CMakeLists.txt)
    add_subdirectory(libs/${layer})
  endif()
endforeach()

file(GLOB semslam_tool_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/tools/*)
foreach(dir IN LISTS semslam_tool_dirs)
  if(EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

if(SEMSLAM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(fuzz)
endif()

if(SEMSLAM_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/CMakeLists.txt)
  add_subdirectory(benchmarks)
endif()
