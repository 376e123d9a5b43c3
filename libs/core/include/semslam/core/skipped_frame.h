// A dataset frame a run left out because one of its files was bad (datasets::OpenOptions::
// skip_bad_frames, the tools' --skip_bad_frames), as run.json's results.skipped_frames lists it.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

namespace semslam {

struct SkippedFrame {
  // Its position among all the dataset's frames (stamp order), as it would have been numbered
  // without the option.
  size_t index = 0;
  std::string name;
  std::filesystem::path file;  // the file that failed
  std::string reason;          // why, naming the file
};

}  // namespace semslam
