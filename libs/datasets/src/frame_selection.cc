#include "semslam/datasets/frame_selection.h"

namespace semslam::datasets {

Status FrameSelection::Check() const {
  if (stride == 0) return InvalidArgument("stride must be >= 1");
  return Status::Ok();
}

Expected<std::vector<size_t>> SelectFrameIndices(const FrameSelection& selection, size_t size,
                                                 const std::string& dataset) {
  SEMSLAM_RETURN_IF_ERROR(selection.Check());
  if (selection.first_frame >= size)
    return InvalidArgument("--first_frame " + std::to_string(selection.first_frame) + " is past the end of " +
                           dataset + ": it has " + std::to_string(size) + " frames (0 .. " +
                           std::to_string(size == 0 ? 0 : size - 1) + ")");
  std::vector<size_t> indices;
  for (size_t i = selection.first_frame; i < size; i += selection.stride) {
    if (selection.max_frames > 0 && indices.size() >= selection.max_frames) break;
    indices.push_back(i);
  }
  return indices;
}

}  // namespace semslam::datasets
