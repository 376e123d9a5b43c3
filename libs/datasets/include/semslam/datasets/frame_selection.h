// Frame selection by index, shared by every stage that takes --first_frame / --stride /
// --max_frames (fuse_tsdf, vio_run, dataset convert): one definition of what they select.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "semslam/core/status.h"

namespace semslam::datasets {

// Frames first_frame, first_frame + stride, first_frame + 2 stride, ... (at most max_frames of
// them; 0 = no limit).
struct FrameSelection {
  size_t first_frame = 0;
  size_t stride = 1;
  size_t max_frames = 0;

  bool SelectsAll() const { return first_frame == 0 && stride == 1 && max_frames == 0; }
  // stride >= 1.
  Status Check() const;
};

// The selected indices of a dataset of `size` frames, in increasing order. Fails
// (kInvalidArgument) when first_frame is past the end, naming `dataset` and the valid range.
Expected<std::vector<size_t>> SelectFrameIndices(const FrameSelection& selection, size_t size,
                                                 const std::string& dataset);

}  // namespace semslam::datasets
