# `dataset` tool: info / convert / list (+ synth when libs/synth provides it).
if(NOT TARGET semslam_datasets)
  return()
endif()
set(dataset_sources main.cc)
set(dataset_deps semslam::pipeline semslam::datasets semslam::core)
set(dataset_have_synth OFF)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/synth_command.cc AND TARGET semslam_synth)
  list(APPEND dataset_sources synth_command.cc)
  list(APPEND dataset_deps semslam::synth)
  set(dataset_have_synth ON)
endif()
set(dataset_have_objects OFF)
if(TARGET semslam_objects)
  list(APPEND dataset_sources cooccurrence_command.cc)
  list(APPEND dataset_deps semslam::objects semslam::io)
  set(dataset_have_objects ON)
endif()
semslam_add_tool(dataset SOURCES ${dataset_sources} DEPS ${dataset_deps})
target_include_directories(dataset PRIVATE ${SEMSLAM_GENERATED_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
# The data dir `dataset list` looks in (DataDir() in main.cc): $SEMSLAM_DATA_DIR, else a
# SEMSLAM_DATA_DIR given at configure time, else ../shared/data from the current directory or
# beside the source tree (whichever exists first, decided at run time), else <build>/data.
get_filename_component(dataset_default_data_dir "${SEMSLAM_DATA_DIR}" ABSOLUTE)
get_filename_component(dataset_source_shared_data "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
set(dataset_data_dir_explicit 1)
if(dataset_default_data_dir STREQUAL dataset_source_shared_data OR dataset_default_data_dir STREQUAL "${CMAKE_BINARY_DIR}/data")
  set(dataset_data_dir_explicit 0)
endif()
target_compile_definitions(dataset PRIVATE SEMSLAM_DEFAULT_DATA_DIR="${dataset_default_data_dir}"
  SEMSLAM_DATA_DIR_EXPLICIT=${dataset_data_dir_explicit}
  SEMSLAM_SOURCE_SHARED_DATA_DIR="${dataset_source_shared_data}"
  SEMSLAM_BUILD_DATA_DIR="${CMAKE_BINARY_DIR}/data")
if(dataset_have_synth)
  target_compile_definitions(dataset PRIVATE SEMSLAM_HAVE_SYNTH)
endif()
if(dataset_have_objects)
  target_compile_definitions(dataset PRIVATE SEMSLAM_HAVE_OBJECTS)
endif()
