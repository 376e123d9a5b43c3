if(NOT TARGET semslam_datasets)
  return()
endif()
semslam_add_test(datasets_test
  SOURCES tum_fixture_test.cc corrupt_frames_test.cc calibrated_views_test.cc
  DEPS semslam::datasets opencv_core opencv_imgcodecs)

semslam_add_test(datasets_realdata_test
  SOURCES realdata_test.cc
  DEPS semslam::datasets opencv_core opencv_imgcodecs
  LABELS realdata)

semslam_add_test(dataset_tool_test
  SOURCES dataset_tool_test.cc
  DEPS semslam::datasets nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs
  LABELS realdata)
if(TARGET dataset)
  add_dependencies(dataset_tool_test dataset)
endif()

# The tools (vio_run, fuse_tsdf, segment, dataset) on corrupt copies of a synth dataset and of a
# few 7-Scenes frames (those tests skip without the shared data).
semslam_add_test(corrupt_inputs_cli_test
  SOURCES corrupt_inputs_cli_test.cc
  DEPS semslam::datasets opencv_core opencv_imgcodecs
  LABELS realdata)
foreach(tool dataset vio_run fuse_tsdf segment)
  if(TARGET ${tool})
    add_dependencies(corrupt_inputs_cli_test ${tool})
  endif()
endforeach()

# Issue 15's dataset paths with the tools: convert / vio_run frame selection, the posed RGB-D
# folder (built from `dataset synth`; the realdata half reads ../shared/data/hololens_dvmvs), the
# models root / data dir messages, terrain depth plausibility, synth --geo and logging, progress.
semslam_add_test(dataset_paths_test
  SOURCES dataset_paths_test.cc dataset_messages_test.cc
  DEPS semslam::datasets semslam::io semslam::io_image nlohmann_json::nlohmann_json)
semslam_add_test(dataset_paths_realdata_test
  SOURCES dataset_paths_realdata_test.cc
  DEPS semslam::datasets semslam::io nlohmann_json::nlohmann_json
  LABELS realdata)
foreach(tool dataset vio_run fuse_tsdf segment)
  if(TARGET ${tool})
    add_dependencies(dataset_paths_test ${tool})
    add_dependencies(dataset_paths_realdata_test ${tool})
  endif()
endforeach()
