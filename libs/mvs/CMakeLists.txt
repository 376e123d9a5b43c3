# libs/mvs: multi-view stereo over core types (view selection, search domain, PatchMatch,
# consistency filtering), and the mvs_depth pipeline (datasets + io + eval depth metrics), built
# when those layers exist.
# georef.cc: GPS fixes, local ENU and the Sim(3) to it (GeographicLib, private to that file).
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
semslam_add_library(mvs
  SOURCES src/view_selection.cc src/search_domain.cc src/patch_match.cc src/consistency.cc src/fusion.cc src/georef.cc
  PUBLIC_DEPS semslam::core
  PRIVATE_DEPS TBB::tbb ${GeographicLib_LIBRARIES})
target_include_directories(semslam_mvs PRIVATE ${GeographicLib_INCLUDE_DIRS})

if(TARGET semslam::io AND TARGET semslam::datasets AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/mvs_depth.cc)
  add_library(semslam_mvs_pipeline src/mvs_depth.cc src/colmap_workspace.cc)
  add_library(semslam::mvs_pipeline ALIAS semslam_mvs_pipeline)
  target_include_directories(semslam_mvs_pipeline PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
  # eval_depth is defined later (libs/eval comes after mvs in SEMSLAM_LAYERS); a target name links fine.
  target_link_libraries(semslam_mvs_pipeline PUBLIC semslam::mvs semslam::datasets semslam::io
    PRIVATE semslam::io_image semslam_eval_depth fmt::fmt nlohmann_json::nlohmann_json opencv_core opencv_imgproc
            opencv_calib3d)
  semslam_set_warnings(semslam_mvs_pipeline)
endif()
