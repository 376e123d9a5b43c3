# Reconstruction metrics of libs/eval: surface sampling, point-to-surface distances, accuracy /
# completeness / F-score variants, semantic metrics and the eval_completeness pipeline:
# target semslam::eval_reconstruction. Needs core + io (PLY, tables). CGAL (AABB tree; its
# target adds -frounding-math to these translation units only), nanoflann (kd-tree), TBB and
# nlohmann_json stay inside the .cc files, linked PRIVATE.
find_package(CGAL REQUIRED)
find_package(nanoflann REQUIRED)
set(SEMSLAM_EVAL_RECONSTRUCTION_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/src/reconstruction_sampling.cc
  ${CMAKE_CURRENT_LIST_DIR}/src/reconstruction_distance.cc
  ${CMAKE_CURRENT_LIST_DIR}/src/reconstruction_metrics.cc
  ${CMAKE_CURRENT_LIST_DIR}/src/reconstruction_align.cc
  ${CMAKE_CURRENT_LIST_DIR}/src/reconstruction_eval.cc)
set(SEMSLAM_EVAL_RECONSTRUCTION_PRIVATE_DEPS CGAL::CGAL nanoflann::nanoflann TBB::tbb nlohmann_json::nlohmann_json)
