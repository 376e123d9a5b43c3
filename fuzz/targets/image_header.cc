// Fuzz target: io::InspectImageBytes, the container checks every image read goes through first
// (the hand-written PNG chunk walk, the JPEG marker walk, the PFM header). A header that parses
// must be self-consistent: a positive size, and for PFM the data bytes it declares present.
// Then io::ReadDepthPfm on the same bytes as a file: depth it returns is finite and >= 0.
#include <cmath>
#include <string_view>

#include "fuzz_util.h"
#include "semslam/io/image_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace semslam;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  auto info = io::InspectImageBytes(bytes, "image");
  fuzz::Report("InspectImageBytes", info);
  if (!info.ok() || info->format.empty()) return 0;
  SEMSLAM_FUZZ_CHECK(info->width > 0 && info->height > 0);
  if (info->format != "pfm") return 0;
  SEMSLAM_FUZZ_CHECK(info->channels == 1 || info->channels == 3);
  SEMSLAM_FUZZ_CHECK(static_cast<double>(info->width) * info->height * info->channels * 4 <= static_cast<double>(size));
  auto depth = io::ReadDepthPfm(fuzz::WriteScratchFile("depth.pfm", bytes));
  fuzz::Report("ReadDepthPfm", depth);
  SEMSLAM_FUZZ_CHECK(depth.ok() == (info->channels == 1));
  if (!depth.ok()) return 0;
  SEMSLAM_FUZZ_CHECK(depth->width() == info->width && depth->height() == info->height);
  for (size_t i = 0; i < depth->num_pixels(); ++i)
    SEMSLAM_FUZZ_CHECK(std::isfinite(depth->data()[i]) && depth->data()[i] >= 0.0f);
  return 0;
}
