// Run-level atomicity of --out: a run writes into a staging folder beside it and publishes the
// whole set on success; failure and interruption leave --out as it was; a lock refuses a second
// concurrent run.
#include "semslam/pipeline/staged_output.h"

#include <fstream>
#include <set>
#include <thread>

#include <gtest/gtest.h>

#include "staging.h"
#include "test_paths.h"

namespace semslam::pipeline {
namespace {

namespace fs = std::filesystem;

void Write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::set<std::string> Listing(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(dir)) names.insert(fs::relative(e.path(), dir).string());
  return names;
}

// A previous semslam output set in dir/out: run.json, a plot and a table.
fs::path PreviousRun(const fs::path& dir) {
  const fs::path out = dir / "out";
  Write(out / "run.json", "{\"completed\": true}\n");
  Write(out / "plots" / "ate.svg", "<svg/>\n");
  Write(out / "results.csv", "old\n");
  return out;
}

TEST(StagedOutputTest, PublishReplacesThePreviousSetAndLeavesNothingBeside) {
  const fs::path dir = testing::ScratchDir();
  const fs::path out = PreviousRun(dir);
  {
    auto stage = StagedOutput::Begin(out, nullptr);
    ASSERT_TRUE(stage.ok()) << stage.status().ToString();
    const fs::path staging = (*stage)->staging();
    EXPECT_EQ(staging.parent_path(), fs::absolute(dir));
    EXPECT_TRUE(fs::is_empty(staging));
    EXPECT_TRUE(fs::exists(out / "plots" / "ate.svg")) << "the previous set stays until publish";
    Write(staging / "results.csv", "new\n");
    Write(staging / "run.json", "{}\n");
    ASSERT_TRUE((*stage)->Publish().ok());
  }
  EXPECT_EQ(Read(out / "results.csv"), "new\n");
  EXPECT_FALSE(fs::exists(out / "plots")) << "a stale file of the previous run survived";
  EXPECT_EQ(Listing(dir), (std::set<std::string>{"out", "out/results.csv", "out/run.json"}));
}

TEST(StagedOutputTest, AnUnpublishedRunLeavesOutAndItsParentAsTheyWere) {
  const fs::path dir = testing::ScratchDir();
  const fs::path out = PreviousRun(dir);
  const auto before = Listing(dir);
  {
    auto stage = StagedOutput::Begin(out, nullptr);
    ASSERT_TRUE(stage.ok());
    Write((*stage)->staging() / "results.csv", "half written");
  }  // the run failed: no Publish()
  EXPECT_EQ(Listing(dir), before);
  EXPECT_EQ(Read(out / "results.csv"), "old\n");

  // A new --out below missing folders: they are removed again.
  const fs::path deep = dir / "a" / "b" / "out";
  {
    auto stage = StagedOutput::Begin(deep, nullptr);
    ASSERT_TRUE(stage.ok());
    EXPECT_TRUE(fs::is_directory(dir / "a" / "b"));
  }
  EXPECT_FALSE(fs::exists(dir / "a"));
}

TEST(StagedOutputTest, ASecondConcurrentRunIsRefusedNamingTheFolder) {
  const fs::path dir = testing::ScratchDir();
  const fs::path out = dir / "out";
  auto first = StagedOutput::Begin(out, nullptr);
  ASSERT_TRUE(first.ok());
  auto second = StagedOutput::Begin(out, nullptr);
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(second.status().message().find("another run"), std::string::npos) << second.status().message();
  EXPECT_NE(second.status().message().find(fs::absolute(out).string()), std::string::npos);
  ASSERT_TRUE((*first)->Publish().ok());
  first->reset();
  auto third = StagedOutput::Begin(out, nullptr);
  EXPECT_TRUE(third.ok()) << "the lock is released with the run";
}

TEST(StagedOutputTest, RefusesToReplaceAFolderThatIsNotASemslamOutput) {
  const fs::path dir = testing::ScratchDir();
  Write(dir / "photos" / "holiday.jpg", "not ours");
  auto stage = StagedOutput::Begin(dir / "photos", nullptr);
  ASSERT_FALSE(stage.ok());
  EXPECT_NE(stage.status().message().find("no run.json"), std::string::npos) << stage.status().message();
  Write(dir / "file", "x");
  EXPECT_FALSE(StagedOutput::Begin(dir / "file", nullptr).ok());
  EXPECT_FALSE(StagedOutput::Begin("/", nullptr).ok());
  EXPECT_EQ(Read(dir / "photos" / "holiday.jpg"), "not ours");
  EXPECT_EQ(Listing(dir), (std::set<std::string>{"file", "photos", "photos/holiday.jpg"}));
}

TEST(StagedOutputTest, InterruptCleanupRemovesTheStagingFolderUntilPublished) {
  const fs::path dir = testing::ScratchDir();
  InterruptCleanup cleanup;
  auto stage = StagedOutput::Begin(dir / "out", &cleanup);
  ASSERT_TRUE(stage.ok());
  const fs::path staging = (*stage)->staging();
  Write(staging / "frame.png", "x");
  // What the signal thread does (it then exits the process while holding the registry).
  size_t ran = 0;
  std::thread([&] { auto held = cleanup.RunAll(&ran); }).join();
  EXPECT_EQ(ran, 1u);
  EXPECT_FALSE(fs::exists(staging));
  EXPECT_FALSE(fs::exists(dir / ".out.lock"));
}

TEST(StagedOutputTest, StaleStagingOfAKilledRunIsRemovedByTheNextRun) {
  const fs::path dir = testing::ScratchDir();
  Write(dir / ".out.partial-999999" / "rgb" / "0.png", "x");
  Write(dir / ".out.old-999999" / "run.json", "{}");
  Write(dir / ".other.partial-1" / "keep", "not ours");
  auto stage = StagedOutput::Begin(dir / "out", nullptr);
  ASSERT_TRUE(stage.ok());
  EXPECT_FALSE(fs::exists(dir / ".out.partial-999999"));
  EXPECT_FALSE(fs::exists(dir / ".out.old-999999"));
  EXPECT_TRUE(fs::exists(dir / ".other.partial-1" / "keep"));
}

TEST(StagedOutputTest, RunStagedPublishesOnlyOkResults) {
  const fs::path dir = testing::ScratchDir();
  const fs::path out = PreviousRun(dir);
  ToolContext context;
  const Status failed = RunStaged(out, context, [](const fs::path& staging) {
    Write(staging / "results.csv", "partial");
    return InvalidArgument("est.txt:3: not a number");
  });
  EXPECT_EQ(failed.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Read(out / "results.csv"), "old\n");
  const Expected<int> ok = RunStaged(out, context, [](const fs::path& staging) -> Expected<int> {
    Write(staging / "run.json", "{}");
    return 7;
  });
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(Listing(out), (std::set<std::string>{"run.json"}));
  EXPECT_EQ(Unstaged(fs::path("/x/.out.partial-1/mesh.ply"), "/x/.out.partial-1", "out"), fs::path("out/mesh.ply"));
  EXPECT_EQ(Unstaged(fs::path("/elsewhere/a.txt"), "/x/.out.partial-1", "out"), fs::path("/elsewhere/a.txt"));
}

}  // namespace
}  // namespace semslam::pipeline
