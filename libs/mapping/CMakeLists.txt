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

# semslam::occupancy: the semantic occupancy octree on liboctomap (liboctomap-dev). OctoMap is linked
# only into this target and what links it (fuse_octree); its headers stay in the .cc files.
find_package(octomap QUIET)
if(octomap_FOUND)
  add_library(semslam_occupancy src/semantic_octree.cc)
  add_library(semslam::occupancy ALIAS semslam_occupancy)
  target_include_directories(semslam_occupancy PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
  target_include_directories(semslam_occupancy SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
  target_link_libraries(semslam_occupancy PUBLIC semslam::mapping PRIVATE octomap octomath TBB::tbb fmt::fmt)
  semslam_set_warnings(semslam_occupancy)
  if(TARGET semslam_mapping_pipeline)
    add_library(semslam_occupancy_pipeline src/fuse_octree.cc)
    add_library(semslam::occupancy_pipeline ALIAS semslam_occupancy_pipeline)
    target_link_libraries(semslam_occupancy_pipeline PUBLIC semslam::occupancy semslam::mapping_pipeline
      PRIVATE semslam::io fmt::fmt)
    semslam_set_warnings(semslam_occupancy_pipeline)
  endif()
else()
  message(STATUS "mapping: liboctomap not found (liboctomap-dev); semslam::occupancy and fuse_octree skipped")
endif()
