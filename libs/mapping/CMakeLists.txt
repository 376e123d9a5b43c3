# libs/mapping: voxel-hashed TSDF + colour + semantic layers, integrators, mesher (core only),
# and the fuse_tsdf pipeline (datasets + io), built when those layers exist.
# OpenMesh (decimate.cc only): label-preserving quadric decimation.
find_package(OpenMesh REQUIRED CONFIG)
semslam_add_library(mapping
  SOURCES src/tsdf_map.cc src/semantic.cc src/weighting.cc src/ray_traversal.cc src/integrator.cc
          src/integrator_common.cc src/band_blocks.cc src/projective_integrator.cc src/ray_casting_integrators.cc
          src/mesher.cc src/map_io.cc src/decimate.cc
  PUBLIC_DEPS semslam::core
  PRIVATE_DEPS TBB::tbb fmt::fmt OpenMeshCore OpenMeshTools)

if(TARGET semslam::io AND TARGET semslam::datasets AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/fuse_tsdf.cc)
  add_library(semslam_mapping_pipeline src/fuse_tsdf.cc)
  add_library(semslam::mapping_pipeline ALIAS semslam_mapping_pipeline)
  target_include_directories(semslam_mapping_pipeline PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
  target_link_libraries(semslam_mapping_pipeline PUBLIC semslam::mapping semslam::datasets semslam::io
    PRIVATE semslam::io_image TBB::tbb fmt::fmt nlohmann_json::nlohmann_json)
  semslam_set_warnings(semslam_mapping_pipeline)
else()
  message(STATUS "mapping: semslam::io / semslam::datasets not available yet; fuse_tsdf pipeline skipped")
endif()
