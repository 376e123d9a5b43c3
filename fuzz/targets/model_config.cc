// Fuzz target: segmentation::LoadModelConfig on a model YAML with a class file and a label map
// beside it (parts model.yaml @@@@ classes.txt @@@@ label_map.yaml; the models root is the same
// folder, so "class_file: classes.txt" and "label_map: label_map.yaml" reach them). No network
// is loaded.
#include "fuzz_util.h"
#include "semslam/segmentation/model_config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace semslam;
  const auto parts = fuzz::SplitParts(data, size, 3);
  const auto dir = fuzz::FreshScratchFolder("model");
  const char* names[3] = {"model.yaml", "classes.txt", "label_map.yaml"};
  for (size_t i = 0; i < parts.size(); ++i) fuzz::WriteFile(dir / names[i], parts[i]);
  auto config = segmentation::LoadModelConfig(dir / "model.yaml", dir);
  fuzz::Report("LoadModelConfig", config);
  if (config.ok()) (void)config->Check();
  return 0;
}
