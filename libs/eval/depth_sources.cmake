# Depth-map metrics of libs/eval (004's error within 1 %, outlier rate, RMSE, mean error, density,
# plus AbsRel and delta < 1.25; result tables through io): target semslam::eval_depth. Core + io only.
set(SEMSLAM_EVAL_DEPTH_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/src/depth_metrics.cc)
