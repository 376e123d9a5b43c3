// The label-map codec (io/label_map.h): YAML by class name, resolved against label sets.
#include "semslam/io/label_map.h"

#include <fstream>

#include <gtest/gtest.h>

#include "test_paths.h"

namespace semslam::io {
namespace {

namespace fs = std::filesystem;

TEST(LabelMap, ResolvesByNameWithDefaultAndIgnoresUnknownSources) {
  const fs::path dir = testing::ScratchDir();
  std::ofstream(dir / "m.yaml") << "# comment\ndefault: other_object\nchair: chair\ndining table: table\n"
                                   "diningtable: table\nzebra: animal\n";
  auto map = ReadLabelMap(dir / "m.yaml");
  ASSERT_TRUE(map.ok()) << map.status().ToString();
  EXPECT_EQ(map->entries.size(), 4u);
  ASSERT_TRUE(map->fallback.has_value());
  auto ids = ResolveLabelMap(*map, {"chair", "diningtable", "toaster"}, IndoorLabelSet(), "the indoor set");
  ASSERT_TRUE(ids.ok()) << ids.status().ToString();
  EXPECT_EQ(*ids, (std::vector<std::optional<uint16_t>>{indoor::kChair, indoor::kTable, indoor::kOtherObject}));
  // Without default: unlisted classes take `unmapped`.
  std::ofstream(dir / "n.yaml") << "chair: chair\n";
  auto bare = ResolveLabelMap(*ReadLabelMap(dir / "n.yaml"), {"chair", "sofa"}, IndoorLabelSet(), "x");
  ASSERT_TRUE(bare.ok());
  EXPECT_EQ((*bare)[0], std::optional<uint16_t>(indoor::kChair));
  EXPECT_FALSE((*bare)[1].has_value());
  // A label set as the source: names by id.
  LabelSet src;
  ASSERT_TRUE(src.Add(LabelInfo{3, "chair", {0, 0, 0}}).ok());
  EXPECT_EQ(NamesById(src), (std::vector<std::string>{"", "", "", "chair"}));
  EXPECT_TRUE(IsYamlLabelMap("a/b.YAML"));
  EXPECT_TRUE(IsYamlLabelMap("b.yml"));
  EXPECT_FALSE(IsYamlLabelMap("b.csv"));
}

TEST(LabelMap, ErrorsNameTheFileAndLine) {
  const fs::path dir = testing::ScratchDir();
  std::ofstream(dir / "bad.yaml") << "chair: chair\nsofa: settee\n";
  auto map = ReadLabelMap(dir / "bad.yaml");
  ASSERT_TRUE(map.ok());
  auto ids = ResolveLabelMap(*map, {"chair"}, IndoorLabelSet(), "the indoor label set");
  ASSERT_FALSE(ids.ok());
  EXPECT_NE(ids.status().message().find("bad.yaml:2"), std::string::npos) << ids.status().message();
  EXPECT_NE(ids.status().message().find("'settee' is not a class of the indoor label set"), std::string::npos);
  std::ofstream(dir / "list.yaml") << "- a\n- b\n";
  EXPECT_FALSE(ReadLabelMap(dir / "list.yaml").ok());
  std::ofstream(dir / "nested.yaml") << "a: {b: c}\n";
  auto nested = ReadLabelMap(dir / "nested.yaml");
  ASSERT_FALSE(nested.ok());
  EXPECT_NE(nested.status().message().find("nested.yaml:1"), std::string::npos) << nested.status().message();
  EXPECT_EQ(ReadLabelMap(dir / "absent.yaml").status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace semslam::io
