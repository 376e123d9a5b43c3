# fuzz/: one fuzz target per reader (fuzz/README.md). Every target is built twice from one object:
#   fuzz_replay_<name>  a replay driver (common/replay_main.cc) in every build, any compiler: the
#                       CTest "fuzz_replay.<name>" (label unit) runs it over fuzz/corpus/<name>/ and
#                       fuzz/regressions/<name>/ (inputs that once crashed a reader);
#   fuzz_<name>         with SEMSLAM_FUZZ=ON (clang-14): the libFuzzer executable scripts/fuzz.sh runs.
# Executables go to BUILD/fuzz/.
add_library(semslam_fuzz_util OBJECT common/fuzz_util.cc)
target_include_directories(semslam_fuzz_util PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(semslam_fuzz_util PUBLIC semslam::core)
semslam_set_warnings(semslam_fuzz_util)

set(SEMSLAM_FUZZ_TARGETS "" CACHE INTERNAL "fuzz targets")

# semslam_add_fuzz_target(<name> SOURCE <file> DEPS ... [DEFINES ...])
function(semslam_add_fuzz_target name)
  cmake_parse_arguments(ARG "" "SOURCE" "DEPS;DEFINES" ${ARGN})
  add_library(fuzz_${name}_obj OBJECT ${ARG_SOURCE})
  target_link_libraries(fuzz_${name}_obj PUBLIC semslam_fuzz_util ${ARG_DEPS})
  target_compile_definitions(fuzz_${name}_obj PRIVATE ${ARG_DEFINES})
  semslam_set_warnings(fuzz_${name}_obj)

  add_executable(fuzz_replay_${name} common/replay_main.cc)
  target_link_libraries(fuzz_replay_${name} PRIVATE fuzz_${name}_obj semslam_fuzz_util ${ARG_DEPS})
  semslam_link_as_needed(fuzz_replay_${name})
  semslam_set_warnings(fuzz_replay_${name})
  set_target_properties(fuzz_replay_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)

  set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  endif()
  add_test(NAME fuzz_replay.${name} COMMAND fuzz_replay_${name} ${inputs})
  set_tests_properties(fuzz_replay.${name} PROPERTIES LABELS "unit;fuzz" TIMEOUT 300)

  if(SEMSLAM_FUZZ)
    add_executable(fuzz_${name} $<TARGET_OBJECTS:fuzz_${name}_obj>)
    target_link_libraries(fuzz_${name} PRIVATE semslam_fuzz_util ${ARG_DEPS})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  endif()
  set(SEMSLAM_FUZZ_TARGETS ${SEMSLAM_FUZZ_TARGETS} ${name} CACHE INTERNAL "fuzz targets")
endfunction()

foreach(fmt tum euroc matrix_lines auto)
  set(format_enum_tum kTum)
  set(format_enum_euroc kEuroc)
  set(format_enum_matrix_lines kMatrixLines)
  set(format_enum_auto kAuto)
  set(file_name trajectory.txt)
  if(fmt STREQUAL "euroc")
    set(file_name data.csv)
  endif()
  semslam_add_fuzz_target(trajectory_${fmt} SOURCE targets/trajectory.cc DEPS semslam::io
    DEFINES SEMSLAM_FUZZ_FORMAT=${format_enum_${fmt}} SEMSLAM_FUZZ_FILE_NAME="${file_name}")
endforeach()
semslam_add_fuzz_target(trajectory_kitti SOURCE targets/trajectory_kitti.cc DEPS semslam::io)
semslam_add_fuzz_target(pose_per_frame SOURCE targets/pose_per_frame.cc DEPS semslam::io)
semslam_add_fuzz_target(ply SOURCE targets/ply.cc DEPS semslam::io)
semslam_add_fuzz_target(colmap_text SOURCE targets/colmap.cc DEPS semslam::io DEFINES SEMSLAM_FUZZ_EXT=".txt")
semslam_add_fuzz_target(colmap_binary SOURCE targets/colmap.cc DEPS semslam::io DEFINES SEMSLAM_FUZZ_EXT=".bin")
semslam_add_fuzz_target(colmap_dense SOURCE targets/colmap_dense.cc DEPS semslam::io)
semslam_add_fuzz_target(calibration_yaml SOURCE targets/calibration_yaml.cc DEPS semslam::io)
semslam_add_fuzz_target(imu_csv SOURCE targets/imu_csv.cc DEPS semslam::io)
semslam_add_fuzz_target(label_csv SOURCE targets/label_csv.cc DEPS semslam::core)
semslam_add_fuzz_target(image_header SOURCE targets/image_header.cc DEPS semslam::io_image)
semslam_add_fuzz_target(result_table SOURCE targets/result_table.cc DEPS semslam::io)
semslam_add_fuzz_target(object_map SOURCE targets/object_map.cc DEPS semslam::io)
semslam_add_fuzz_target(dataset_tum SOURCE targets/dataset_tum.cc DEPS semslam::datasets)
semslam_add_fuzz_target(dataset_euroc SOURCE targets/dataset_euroc.cc DEPS semslam::datasets)
semslam_add_fuzz_target(dataset_7scenes SOURCE targets/dataset_7scenes.cc DEPS semslam::datasets)
semslam_add_fuzz_target(dataset_middlebury_mview SOURCE targets/dataset_calibrated_views.cc DEPS semslam::datasets
  DEFINES SEMSLAM_FUZZ_LAYOUT="middlebury_mview")
semslam_add_fuzz_target(dataset_strecha SOURCE targets/dataset_calibrated_views.cc DEPS semslam::datasets
  DEFINES SEMSLAM_FUZZ_LAYOUT="strecha")
semslam_add_fuzz_target(model_config SOURCE targets/model_config.cc DEPS semslam::segmentation)
semslam_add_fuzz_target(config_loader SOURCE targets/config_loader.cc DEPS semslam::pipeline)

# The seed generator (writes small valid files with the project's own writers; fuzz/README.md).
# Built on request only (cmake --build BUILD --target fuzz_make_seeds).
add_executable(fuzz_make_seeds EXCLUDE_FROM_ALL seeds/make_seeds.cc)
target_link_libraries(fuzz_make_seeds PRIVATE semslam::io semslam::pipeline semslam::core)
semslam_link_as_needed(fuzz_make_seeds)
semslam_set_warnings(fuzz_make_seeds)
set_target_properties(fuzz_make_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)

# The list of targets for scripts/fuzz.sh.
string(REPLACE ";" "\n" fuzz_target_lines "${SEMSLAM_FUZZ_TARGETS}")
file(WRITE ${CMAKE_BINARY_DIR}/fuzz/targets.txt "${fuzz_target_lines}\n")
