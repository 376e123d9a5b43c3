// Fuzz target: io::ReadTrajectory on one trajectory file in the format SEMSLAM_FUZZ_FORMAT
// (fuzz/CMakeLists.txt builds trajectory_tum, trajectory_euroc, trajectory_matrix_lines and
// trajectory_auto from this file; kAuto also runs the format detection). The input is the file.
// The duplicate-stamp policy cycles with the input size so that all three are reached.
#include "fuzz_util.h"
#include "semslam/io/trajectory_io.h"

#ifndef SEMSLAM_FUZZ_FORMAT
#error "define SEMSLAM_FUZZ_FORMAT (kTum, kEuroc, kMatrixLines or kAuto)"
#endif

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace semslam;
  const auto path = fuzz::WriteScratchFile(SEMSLAM_FUZZ_FILE_NAME, data, size);
  io::TrajectoryReadOptions options;
  options.format = io::TrajectoryFormat::SEMSLAM_FUZZ_FORMAT;
  options.duplicate_stamps = static_cast<io::DuplicateStamps>(size % 3);
  auto trajectory = io::ReadTrajectory(path, options);
  fuzz::Report("ReadTrajectory", trajectory);
  if (trajectory.ok()) SEMSLAM_FUZZ_CHECK(trajectory->size() <= size);
  return 0;
}
