// Fuzz target: the object-map codec (io/object_map_io.h). objects.json: a map that parses must
// survive its own writer (the re-parsed map writes the same JSON, every box valid); tracks.txt
// (the input after the first "@@@@" line, fuzz/README.md): a file that reads must write and read
// back to the same number of tracked boxes, every box valid.
#include <string>

#include "fuzz_util.h"
#include "semslam/io/object_map_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace semslam;
  const auto parts = fuzz::SplitParts(data, size, 2);
  const std::string json(parts[0]);
  auto map = io::ParseObjectMapJson(json, "objects.json");
  fuzz::Report("ParseObjectMapJson", map);
  if (map.ok()) {
    for (const auto& o : map->objects) SEMSLAM_FUZZ_CHECK(o.box.IsValid());
    const std::string written = io::ObjectMapToJson(*map);
    auto again = io::ParseObjectMapJson(written, "objects.json (rewritten)");
    SEMSLAM_FUZZ_CHECK(again.ok() && io::ObjectMapToJson(*again) == written);
  }
  if (parts.size() < 2) return 0;
  const auto path = fuzz::WriteScratchFile("tracks.txt", parts[1]);
  auto tracks = io::ReadTracksTxt(path);
  fuzz::Report("ReadTracksTxt", tracks);
  if (!tracks.ok()) return 0;
  for (const auto& t : *tracks) SEMSLAM_FUZZ_CHECK(t.box.IsValid());
  const auto out = fuzz::ScratchDir() / "tracks_rewritten.txt";
  SEMSLAM_FUZZ_CHECK(io::WriteTracksTxt(out, *tracks).ok());
  auto back = io::ReadTracksTxt(out);
  SEMSLAM_FUZZ_CHECK(back.ok() && back->size() == tracks->size());
  return 0;
}
