# eval_ate: trajectory evaluation over libs/eval.
# Links the trajectory metrics only (no CGAL/nanoflann/OpenCV; see docs/architecture.md).
if(NOT TARGET semslam_eval_trajectory)
  message(STATUS "eval_ate: skipped (libs/eval has no trajectory sources)")
  return()
endif()
semslam_add_tool(eval_ate SOURCES main.cc DEPS semslam::eval_trajectory)
# A dataset folder as --gt needs the dataset readers (optional).
if(TARGET semslam_datasets)
  target_link_libraries(eval_ate PRIVATE semslam::datasets)
  target_compile_definitions(eval_ate PRIVATE SEMSLAM_EVAL_ATE_WITH_DATASETS=1)
endif()
