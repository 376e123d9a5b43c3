# Trajectory metrics of libs/eval (ATE/RPE/KITTI/rpg, alignment, association, reports and SVG
# plots): target semslam::eval_trajectory. Needs core + io (trajectory files, tables) only;
# nlohmann_json stays inside the .cc files. No CGAL, nanoflann, TBB or OpenCV.
set(SEMSLAM_EVAL_TRAJECTORY_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/src/association.cc
  ${CMAKE_CURRENT_LIST_DIR}/src/alignment.cc
  ${CMAKE_CURRENT_LIST_DIR}/src/trajectory_metrics.cc
  ${CMAKE_CURRENT_LIST_DIR}/src/trajectory_report.cc
  ${CMAKE_CURRENT_LIST_DIR}/src/trajectory_report_names.cc
  ${CMAKE_CURRENT_LIST_DIR}/src/trajectory_report_plots.cc
  ${CMAKE_CURRENT_LIST_DIR}/src/trajectory_report_svg.cc)
set(SEMSLAM_EVAL_TRAJECTORY_PRIVATE_DEPS nlohmann_json::nlohmann_json)
