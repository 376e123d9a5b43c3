// Fuzz target: io::ReadColmapModel on a model folder of three files with the extension
// SEMSLAM_FUZZ_EXT (".txt" for colmap_text, ".bin" for colmap_binary; parts: cameras @@@@ images
// @@@@ points3D). A missing part leaves its file out.
#include "fuzz_util.h"
#include "semslam/io/colmap_model.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace semslam;
  const auto parts = fuzz::SplitParts(data, size, 3);
  const auto dir = fuzz::FreshScratchFolder("colmap");
  const char* names[3] = {"cameras", "images", "points3D"};
  for (size_t i = 0; i < parts.size(); ++i) fuzz::WriteFile(dir / (std::string(names[i]) + SEMSLAM_FUZZ_EXT), parts[i]);
  auto model = io::ReadColmapModel(dir);
  fuzz::Report("ReadColmapModel", model);
  return 0;
}
