# segment benchmark: shipped model configs on 7-Scenes frames, ours vs OpenCV dnn's plain default path.
if(NOT TARGET semslam_segmentation)
  message(STATUS "segment_benchmark: skipped (libs/segmentation not built)")
  return()
endif()
add_executable(segment_benchmark segment_benchmark.cc)
target_link_libraries(segment_benchmark PRIVATE semslam::segmentation semslam::io_image opencv_core opencv_imgproc
                                                opencv_imgcodecs opencv_dnn)
target_compile_definitions(segment_benchmark PRIVATE SEMSLAM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
semslam_set_warnings(segment_benchmark)

# structure_eval: geometric structure labeller against synthetic sequences' exact labels.
if(TARGET semslam_datasets AND TARGET semslam_synth)
  add_executable(structure_eval structure_eval.cc)
  target_link_libraries(structure_eval PRIVATE semslam::segmentation semslam::datasets semslam::io_image semslam::synth)
  semslam_set_warnings(structure_eval)
endif()
