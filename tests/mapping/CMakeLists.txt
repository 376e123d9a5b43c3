semslam_add_test(mapping_test
  SOURCES mapping_test.cc weighting_test.cc ray_traversal_test.cc integrator_test.cc
  DEPS semslam::mapping)

if(TARGET semslam::mapping_pipeline AND TARGET fuse_tsdf)
  semslam_add_test(fuse_tsdf_cli_test
    SOURCES fuse_tsdf_cli_test.cc
    DEPS semslam::mapping_pipeline semslam::io_image nlohmann_json::nlohmann_json fmt::fmt)
  add_dependencies(fuse_tsdf_cli_test fuse_tsdf)

  if(TARGET dataset)
    semslam_add_test(fuse_tsdf_labels_test
      SOURCES fuse_tsdf_labels_test.cc fuse_tsdf_provider_test.cc
      DEPS semslam::mapping_pipeline semslam::io_image nlohmann_json::nlohmann_json)
    add_dependencies(fuse_tsdf_labels_test fuse_tsdf dataset)
  endif()

  semslam_add_test(fuse_tsdf_realdata_test
    SOURCES fuse_tsdf_realdata_test.cc
    DEPS semslam::mapping_pipeline
    LABELS realdata)
endif()

if(TARGET semslam::occupancy)
  semslam_add_test(octree_test SOURCES octree_test.cc DEPS semslam::occupancy octomap octomath)
  if(TARGET semslam::datasets)
    semslam_add_test(octree_realdata_test SOURCES octree_realdata_test.cc
      DEPS semslam::occupancy semslam::datasets octomap octomath LABELS realdata)
  endif()
endif()

if(TARGET semslam::occupancy AND TARGET fuse_octree)
  semslam_add_test(fuse_octree_cli_test
    SOURCES fuse_octree_cli_test.cc
    DEPS semslam::occupancy semslam::io semslam::io_image octomap octomath nlohmann_json::nlohmann_json)
  add_dependencies(fuse_octree_cli_test fuse_octree)
endif()

if(TARGET semslam::eval_reconstruction)
  semslam_add_test(decimate_test
    SOURCES decimate_test.cc
    DEPS semslam::mapping semslam::eval_reconstruction)
endif()
