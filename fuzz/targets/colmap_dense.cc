// Fuzz target: io::ReadColmapDenseArray (COLMAP's depth / normal map .bin: "w&h&c&" + float32).
// An array that reads holds exactly the header's w * h * c values, no more than the file has, and
// survives its own writer: written and read again it is the same array, bit for bit.
#include <cstring>

#include "fuzz_util.h"
#include "semslam/io/colmap_model.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace semslam;
  const auto path = fuzz::WriteScratchFile("depth.geometric.bin", data, size);
  auto array = io::ReadColmapDenseArray(path);
  fuzz::Report("ReadColmapDenseArray", array);
  if (!array.ok()) return 0;
  const size_t values = array->num_pixels() * static_cast<size_t>(array->channels());
  SEMSLAM_FUZZ_CHECK(values * sizeof(float) <= size);
  const auto again_path = fuzz::WriteScratchFile("again.bin", std::string_view{});
  SEMSLAM_FUZZ_CHECK(io::WriteColmapDenseArray(again_path, *array).ok());
  auto again = io::ReadColmapDenseArray(again_path);
  SEMSLAM_FUZZ_CHECK(again.ok() && again->width() == array->width() && again->height() == array->height() &&
                     again->channels() == array->channels() &&
                     std::memcmp(again->data(), array->data(), values * sizeof(float)) == 0);
  return 0;
}
