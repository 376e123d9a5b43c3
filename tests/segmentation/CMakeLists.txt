semslam_add_test(segmentation_test
  SOURCES model_config_test.cc decoders_test.cc structure_labeller_test.cc detection_labels_test.cc
  DEPS semslam::segmentation semslam::io)
semslam_add_test(segmentation_realdata_test
  SOURCES models_realdata_test.cc structure_realdata_test.cc segment_tool_test.cc detector_fusion_realdata_test.cc
          semantic_map_realdata_test.cc
  DEPS semslam::segmentation semslam::io_image nlohmann_json::nlohmann_json
  LABELS realdata)
if(TARGET segment)
  add_dependencies(segmentation_realdata_test segment)
endif()
foreach(tool fuse_tsdf semantic_map dataset)
  if(TARGET ${tool})
    add_dependencies(segmentation_realdata_test ${tool})
  endif()
endforeach()
if(TARGET semslam_synth AND TARGET semslam_datasets)
  semslam_add_test(segmentation_synth_test
    SOURCES structure_synth_test.cc
    DEPS semslam::segmentation semslam::synth semslam::datasets semslam::io_image)
endif()
