semslam_add_library(core
  SOURCES
    src/alignment.cc src/check.cc src/status.cc src/so3.cc src/rigid3.cc src/camera.cc src/trajectory.cc src/image.cc
    src/label_set.cc src/memory.cc src/mesh.cc src/logging.cc src/progress.cc src/timer.cc src/file_util.cc src/box3.cc src/assignment.cc
  PUBLIC_DEPS Eigen3::Eigen spdlog::spdlog fmt::fmt Threads::Threads)
