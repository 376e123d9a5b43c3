#include <system_error>
#include <vector>

#include "spec_source.h"

namespace semslam::datasets {

Expected<std::unique_ptr<FrameSource>> OpenDataset(const std::filesystem::path& path, const OpenOptions& options) {
  SEMSLAM_ASSIGN_OR_RETURN(internal::SourceSpec spec, internal::LoadSpec(path, options));
  return internal::Finalize(std::move(spec), options);
}

}  // namespace semslam::datasets
