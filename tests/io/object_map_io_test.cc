#include "semslam/io/object_map_io.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "test_util.h"

namespace semslam::io {
namespace {

namespace fs = std::filesystem;

fs::path ObjectsTestDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("semslam_objects_io_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

MapObjectRecord SampleObject() {
  MapObjectRecord o;
  o.id = 7;
  o.class_name = "chair";
  o.class_id = 5;
  o.score = 0.75;
  o.distribution = {{"chair", 0.75}, {"sofa", 0.25}};
  o.box.center = Eigen::Vector3d(1.5, -0.25, 0.45);
  o.box.size = Eigen::Vector3d(0.5, 0.45, 0.9);
  o.box.yaw = 0.3;
  o.points = 1234;
  o.first_frame = "0.100000";
  o.last_frame = "2.300000";
  o.observations = 12;
  o.dynamic = true;
  return o;
}

TEST(ObjectMapIo, JsonRoundTripKeepsEveryField) {
  const fs::path dir = ObjectsTestDir("roundtrip");
  ObjectMapFile map;
  map.objects = {SampleObject()};
  ASSERT_TRUE(WriteObjectMapJson(dir / "objects.json", map).ok());
  auto back = ReadObjectMapJson(dir / "objects.json");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->objects.size(), 1u);
  const MapObjectRecord& o = back->objects[0];
  EXPECT_EQ(o.id, 7);
  EXPECT_EQ(o.class_name, "chair");
  EXPECT_EQ(o.class_id, 5);
  EXPECT_DOUBLE_EQ(o.score, 0.75);
  ASSERT_EQ(o.distribution.size(), 2u);
  EXPECT_EQ(o.distribution[0].first, "chair");
  EXPECT_DOUBLE_EQ(o.distribution[1].second, 0.25);
  EXPECT_TRUE(o.box.center.isApprox(Eigen::Vector3d(1.5, -0.25, 0.45)));
  EXPECT_TRUE(o.box.size.isApprox(Eigen::Vector3d(0.5, 0.45, 0.9)));
  EXPECT_DOUBLE_EQ(o.box.yaw, 0.3);
  EXPECT_EQ(o.points, 1234);
  EXPECT_EQ(o.last_frame, "2.300000");
  EXPECT_EQ(o.observations, 12);
  EXPECT_TRUE(o.dynamic);
  fs::remove_all(dir);
}

TEST(ObjectMapIo, MinimalHandWrittenGroundTruthReads) {
  auto map = ParseObjectMapJson(R"({"objects": [{"class": "table", "center": [0, 1, 0.4], "size": [1.2, 0.8, 0.8], "yaw": 0}]})", "gt.json");
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  ASSERT_EQ(map->objects.size(), 1u);
  EXPECT_EQ(map->objects[0].id, 1);
  EXPECT_EQ(map->objects[0].class_id, -1);
  EXPECT_TRUE(map->up.isApprox(Eigen::Vector3d::UnitZ()));
}

// A non-unit "up" is normalized once; the written map reads back to the same text (the fuzz target
// object_map found a re-normalization moving the last bit).
TEST(ObjectMapIo, UpIsNormalizedOnceAndRoundTripsExactly) {
  auto map = ParseObjectMapJson(R"({"up": [1, 0, 1], "objects": []})", "up.json");
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  EXPECT_NEAR(map->up.norm(), 1.0, 1e-15);
  const std::string written = ObjectMapToJson(*map);
  auto again = ParseObjectMapJson(written, "up2.json");
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(ObjectMapToJson(*again), written);
  EXPECT_FALSE(ParseObjectMapJson(R"({"up": [0, 0, 0], "objects": []})", "zero.json").ok());
  // Huge components: the norm must not overflow to a zero vector (the fuzzer's second finding).
  auto huge = ParseObjectMapJson(R"({"up": [1, 1, 3.3e271], "objects": []})", "huge.json");
  ASSERT_TRUE(huge.ok()) << huge.status().ToString();
  EXPECT_NEAR(huge->up.z(), 1.0, 1e-12);
  auto huge_again = ParseObjectMapJson(ObjectMapToJson(*huge), "huge2.json");
  ASSERT_TRUE(huge_again.ok());
  EXPECT_EQ(ObjectMapToJson(*huge_again), ObjectMapToJson(*huge));
}

TEST(ObjectMapIo, MalformedObjectsAreErrorsNamingTheField) {
  const char* bad[] = {
      R"({"objects": [{"center": [0, 0, 0], "size": [1, 1, 1], "yaw": 0}]})",                          // no class
      R"({"objects": [{"class": "a", "center": [0, 0], "size": [1, 1, 1], "yaw": 0}]})",               // 2-vector
      R"({"objects": [{"class": "a", "center": [0, 0, 0], "size": [1, -1, 1], "yaw": 0}]})",           // negative size
      R"({"objects": [{"class": "a", "center": [0, 0, 0], "size": [1, 1, 1], "yaw": 0, "score": 2}]})",  // score > 1
      R"({"objects": [{"id": 2, "class": "a", "center": [0, 0, 0], "size": [1, 1, 1], "yaw": 0},
                      {"id": 2, "class": "b", "center": [0, 0, 0], "size": [1, 1, 1], "yaw": 0}]})",    // duplicate id
      R"({"objects": 3})", "not json"};
  for (const char* text : bad) {
    auto map = ParseObjectMapJson(text, "bad.json");
    EXPECT_FALSE(map.ok()) << text;
    if (!map.ok()) {
      EXPECT_NE(map.status().message().find("bad.json"), std::string::npos);
    }
  }
}

TEST(ObjectMapIo, TracksRoundTripAndLineErrors) {
  const fs::path dir = ObjectsTestDir("tracks");
  TrackedBox t;
  t.stamp_s = 1.25;
  t.track_id = 3;
  t.class_name = "dining table";
  t.box.center = Eigen::Vector3d(1, 2, 0.5);
  t.box.size = Eigen::Vector3d(1.5, 0.75, 0.75);
  t.box.yaw = -0.5;
  ASSERT_TRUE(WriteTracksTxt(dir / "tracks.txt", {t, t}).ok());
  auto back = ReadTracksTxt(dir / "tracks.txt");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->size(), 2u);
  EXPECT_EQ((*back)[0].class_name, "dining_table");
  EXPECT_EQ((*back)[1].track_id, 3);
  EXPECT_DOUBLE_EQ((*back)[0].stamp_s, 1.25);
  EXPECT_TRUE((*back)[0].box.size.isApprox(t.box.size));

  testing::WriteText(dir / "short.txt", "# header\n1.0 1 chair 0 0 0 1 1 1\n");
  EXPECT_ERROR_AT(ReadTracksTxt(dir / "short.txt").status(), dir / "short.txt", 2);
  testing::WriteText(dir / "nan.txt", "1.0 1 chair 0 nan 0 1 1 1 0\n");
  EXPECT_ERROR_AT(ReadTracksTxt(dir / "nan.txt").status(), dir / "nan.txt", 1);
  testing::WriteText(dir / "neg.txt", "1.0 1 chair 0 0 0 1 -1 1 0\n");
  EXPECT_ERROR_AT(ReadTracksTxt(dir / "neg.txt").status(), dir / "neg.txt", 1);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace semslam::io
