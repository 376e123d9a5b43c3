// Fuzz target: io::ReadPly on one PLY file (ASCII, binary little- and big-endian). A mesh that
// reads must pass Mesh::Validate (attribute sizes, face indices in range).
#include "fuzz_util.h"
#include "semslam/io/ply.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace semslam;
  const auto path = fuzz::WriteScratchFile("mesh.ply", data, size);
  auto mesh = io::ReadPly(path);
  fuzz::Report("ReadPly", mesh);
  if (mesh.ok()) SEMSLAM_FUZZ_CHECK(mesh->Validate().ok());
  return 0;
}
