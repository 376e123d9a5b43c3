// --config loading: YAML/JSON read against the options' own JSON as a schema.
#include "config_loader.h"

#include <fstream>

#include <gtest/gtest.h>

#include "run_record.h"
#include "semslam/core/file_util.h"

namespace semslam::pipeline {
namespace {

enum class Mode { kFast, kExact };
const char* ModeName(Mode m) { return m == Mode::kFast ? "fast" : "exact"; }
Expected<Mode> ParseMode(const std::string& s) {
  if (s == "fast") return Mode::kFast;
  if (s == "exact") return Mode::kExact;
  return InvalidArgument("unknown mode '" + s + "' (expected fast or exact)");
}
SEMSLAM_JSON_ENUM(Mode, ModeName, ParseMode)

struct Inner {
  double sigma_m = 0.5;
  size_t window = 15;
  bool enabled = true;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(Inner, sigma_m, window, enabled)

struct Options {
  std::string name = "default";
  int level = 3;
  Mode mode = Mode::kFast;
  std::vector<double> thresholds{0.01, 0.05};
  std::optional<double> t_end_s;
  Inner inner;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(Options, name, level, mode, thresholds, t_end_s, inner)

class ConfigTest : public ::testing::Test {
 protected:
  std::filesystem::path Write(const std::string& name, const std::string& text) {
    const auto path = dir_ / name;
    std::ofstream(path) << text;
    return path;
  }
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("semslam_config_test_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(ConfigTest, YamlSetsOnlyTheKeysItNames) {
  Options o;
  o.level = 7;  // set before loading (e.g. by an earlier file): kept where the file is silent
  const auto path = Write("c.yaml",
                          "name: 2011        # a string field takes a number-looking value as text\n"
                          "mode: exact\n"
                          "thresholds: [0.1, 0.2, 0.3]\n"
                          "t_end_s: 12.5\n"
                          "inner:\n"
                          "  window: 4\n");
  ASSERT_TRUE(LoadConfigInto(path, &o).ok());
  EXPECT_EQ(o.name, "2011");
  EXPECT_EQ(o.level, 7);
  EXPECT_EQ(o.mode, Mode::kExact);
  EXPECT_EQ(o.thresholds, (std::vector<double>{0.1, 0.2, 0.3}));
  ASSERT_TRUE(o.t_end_s.has_value());
  EXPECT_EQ(*o.t_end_s, 12.5);
  EXPECT_EQ(o.inner.window, 4u);
  EXPECT_EQ(o.inner.sigma_m, 0.5);
  EXPECT_TRUE(o.inner.enabled);
}

TEST_F(ConfigTest, JsonFilesAndTextReadTheSameWay) {
  Options a, b;
  const std::string text = R"({"level": -2, "inner": {"sigma_m": 1e-310, "enabled": false}})";
  ASSERT_TRUE(LoadConfigInto(Write("c.json", text), &a).ok());
  ASSERT_TRUE(LoadConfigText(text, "inline", &b).ok());
  for (const Options* o : {&a, &b}) {
    EXPECT_EQ(o->level, -2);
    EXPECT_EQ(o->inner.sigma_m, 1e-310);  // a subnormal is a valid number
    EXPECT_FALSE(o->inner.enabled);
  }
}

TEST_F(ConfigTest, RunJsonOptionsAreAValidConfig) {
  Options o;
  o.name = "run";
  o.inner.window = 9;
  o.mode = Mode::kExact;
  RunRecord record;
  record.options = o;
  const nlohmann::json run = RunJson(ToolContext{"tool", "tool --x", "", false}, record);
  Options back;
  ASSERT_TRUE(LoadConfigText(run.at("options").dump(), "run.json", &back).ok());
  EXPECT_EQ(nlohmann::json(back), nlohmann::json(o));
}

TEST_F(ConfigTest, ErrorsNameFileLineAndKey) {
  struct Case {
    const char* text;
    const char* expected;
  };
  const Case cases[] = {
      {"name: a\ninnr:\n  window: 3\n", "c.yaml:2: unknown option 'innr'"},
      {"inner:\n  windw: 3\n", "c.yaml:2: unknown option 'inner.windw'"},
      {"level: 2.5\n", "c.yaml:1: option 'level': expected a whole number, found 2.5"},
      {"inner:\n  window: -3\n", "c.yaml:2: option 'inner.window': expected a non-negative whole number, found -3"},
      {"inner:\n  sigma_m: abc\n", "option 'inner.sigma_m': expected a number, found 'abc'"},
      {"inner:\n  sigma_m: 1e999\n", "option 'inner.sigma_m': expected a number"},
      {"inner:\n  enabled: 1\n", "option 'inner.enabled': expected true or false"},
      {"mode: slow\n", "unknown mode 'slow' (expected fast or exact)"},
      {"thresholds: 0.1\n", "option 'thresholds': expected a list"},
      {"inner: 3\n", "option 'inner': expected a mapping of options"},
      {"- a\n- b\n", "expected a mapping of options"},
      {"name: [unclosed\n", "c.yaml:"},
  };
  for (const Case& c : cases) {
    Options o;
    const Status s = LoadConfigInto(Write("c.yaml", c.text), &o);
    ASSERT_FALSE(s.ok()) << c.text;
    EXPECT_NE(s.message().find(c.expected), std::string::npos) << c.text << " -> " << s.message();
    EXPECT_EQ(nlohmann::json(o), nlohmann::json(Options{})) << "a failed load left options changed: " << c.text;
  }
  Options o;
  const Status missing = LoadConfigInto(dir_ / "absent.yaml", &o);
  EXPECT_EQ(missing.code(), StatusCode::kNotFound);
  EXPECT_NE(missing.message().find("absent.yaml"), std::string::npos);
}

TEST_F(ConfigTest, EmptyFileChangesNothing) {
  Options o;
  ASSERT_TRUE(LoadConfigInto(Write("c.yaml", "# only a comment\n"), &o).ok());
  EXPECT_EQ(nlohmann::json(o), nlohmann::json(Options{}));
}

TEST(RunRecordTest, EveryToolHasTheSameTopLevelFields) {
  RunRecord record;
  record.results["frames"] = 3;
  record.warnings = {"w"};
  const nlohmann::json j = RunJson(ToolContext{"fuse_tsdf", "fuse_tsdf --dataset d", "cfg.yaml", false}, record);
  std::vector<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.push_back(k);
  std::sort(keys.begin(), keys.end());
  EXPECT_EQ(keys, (std::vector<std::string>{"command_line", "completed", "config", "finished_utc", "inputs",
                                            "options", "peak_rss_mb", "results", "timings", "tool", "version",
                                            "warnings"}));
  EXPECT_EQ(j["tool"], "fuse_tsdf");
  EXPECT_EQ(j["config"], "cfg.yaml");
  EXPECT_EQ(j["completed"], true);
  EXPECT_EQ(j["results"]["frames"], 3);
}

TEST(RunRecordTest, SummaryTimingsGoToTimings) {
  RunRecord record;
  SplitResultsAndTimings({{"frames", 2}, {"timings", {{"read", {{"median_ms", 1.5}}}}}, {"total_s", 4.0}}, &record);
  EXPECT_EQ(record.results, (nlohmann::json{{"frames", 2}}));
  EXPECT_EQ(record.timings["read"]["median_ms"], 1.5);
  EXPECT_EQ(record.timings["total_s"], 4.0);
}

}  // namespace
}  // namespace semslam::pipeline
