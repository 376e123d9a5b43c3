// Bounded reading of raw TSDF map files (mapping::LoadMap): the block count is checked against
// the bytes left before any block is allocated; corrupt flags and non-finite voxels are errors
// naming the file.
#include <cmath>
#include <cstring>
#include <limits>

#include <gtest/gtest.h>

#include "semslam/core/file_util.h"
#include "semslam/mapping/map_io.h"
#include "test_paths.h"
#include "test_util.h"

namespace semslam::mapping {
namespace {
namespace fs = std::filesystem;

constexpr size_t kCountOffset = 16 + 4 + 4 + 8 + 8 + 4;  // magic, version, block size, voxel, truncation, classes
constexpr size_t kFirstBlock = kCountOffset + 8;

std::string SavedMap(const fs::path& path) {
  TsdfMap map(0.05);
  map.set_truncation_m(0.2);
  for (int x = 0; x < 3; ++x) {
    Block* b = map.AllocateBlock({x, 0, 0});
    for (TsdfVoxel& v : b->voxels) {
      v.distance = 0.1f;
      v.weight = 1.0f;
    }
  }
  EXPECT_TRUE(SaveMap(path, map).ok());
  return *ReadFileToString(path);
}

template <typename T>
void Poke(std::string* data, size_t offset, T v) {
  std::memcpy(data->data() + offset, &v, sizeof(T));
}

TEST(BoundedMapIo, CountsFlagsAndValuesAreChecked) {
  const fs::path dir = testing::ScratchDir();
  const std::string good = SavedMap(dir / "good.tsdf");
  auto ok = LoadMap(dir / "good.tsdf");
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_EQ(ok->num_blocks(), 3u);

  std::string huge = good;
  Poke<uint64_t>(&huge, kCountOffset, uint64_t{1} << 50);
  testing::WriteText(dir / "huge.tsdf", huge);
  Status st = LoadMap(dir / "huge.tsdf").status();
  EXPECT_EQ(st.code(), StatusCode::kParseError);
  EXPECT_NE(st.message().find("huge.tsdf"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("1125899906842624 blocks"), std::string::npos) << st.message();

  std::string flag = good;
  Poke<uint8_t>(&flag, kFirstBlock + 12, 7);
  testing::WriteText(dir / "flag.tsdf", flag);
  st = LoadMap(dir / "flag.tsdf").status();
  EXPECT_NE(st.message().find("semantic flag 7"), std::string::npos) << st.message();

  std::string nan = good;
  Poke<float>(&nan, kFirstBlock + 13, std::numeric_limits<float>::quiet_NaN());
  testing::WriteText(dir / "nan.tsdf", nan);
  st = LoadMap(dir / "nan.tsdf").status();
  EXPECT_NE(st.message().find("non-finite voxel"), std::string::npos) << st.message();

  std::string trunc = good;
  Poke<double>(&trunc, 16 + 4 + 4 + 8, std::numeric_limits<double>::infinity());
  testing::WriteText(dir / "trunc.tsdf", trunc);
  st = LoadMap(dir / "trunc.tsdf").status();
  EXPECT_NE(st.message().find("truncation inf"), std::string::npos) << st.message();
}

}  // namespace
}  // namespace semslam::mapping
