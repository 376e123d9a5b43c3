// Paths for tests: the shared real data and models (outside the repository), the build's
// tool binaries, and per-test scratch folders.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

namespace semslam::testing {

inline std::filesystem::path EnvOr(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return std::filesystem::path(v != nullptr && *v != '\0' ? v : fallback);
}

inline std::filesystem::path SharedDataDir() { return EnvOr("SEMSLAM_DATA_DIR", SEMSLAM_DEFAULT_DATA_DIR); }
inline std::filesystem::path SharedModelsDir() { return EnvOr("SEMSLAM_MODELS_DIR", SEMSLAM_DEFAULT_MODELS_DIR); }
inline std::filesystem::path SourceDir() { return std::filesystem::path(SEMSLAM_TEST_SOURCE_DIR); }
inline std::filesystem::path BinDir() { return EnvOr("SEMSLAM_BIN_DIR", SEMSLAM_TEST_BIN_DIR); }

// A tool of the build as a path string, and a path single-quoted for a shell command line.
inline std::string ToolPath(const std::string& tool) { return (BinDir() / tool).string(); }
inline std::string ShellQuoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

// Scratch root of this test process: temp/semslam_tests/<pid>, so that suites running at the same
// time (several build trees, ctest -j) never share a folder.
inline std::filesystem::path ScratchRoot() {
  return std::filesystem::temp_directory_path() / "semslam_tests" / std::to_string(::getpid());
}

// A fresh, empty scratch folder named after the running test.
inline std::filesystem::path ScratchDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string(info->test_suite_name()) + "." + info->name();
  for (char& c : name)
    if (c == '/') c = '_';
  const auto dir = ScratchRoot() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// Runs a shell command, returns its exit status (0..255), stdout+stderr into *output.
inline int RunCommand(const std::string& cmd, std::string* output = nullptr) {
  const std::string full = cmd + " 2>&1";
  FILE* pipe = popen(full.c_str(), "r");
  if (pipe == nullptr) return -1;
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), pipe)) > 0) out.append(buf, n);
  const int status = pclose(pipe);
  if (output != nullptr) *output = out;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace semslam::testing

// Skips the test with a printed reason when a shared data / model path is missing.
#define SEMSLAM_REQUIRE_PATH(path_expr)                                                   \
  do {                                                                                    \
    const std::filesystem::path semslam_required_ = (path_expr);                          \
    if (!std::filesystem::exists(semslam_required_))                                      \
      GTEST_SKIP() << "real data not available: " << semslam_required_.string()           \
                   << " is absent (set SEMSLAM_DATA_DIR / SEMSLAM_MODELS_DIR)";           \
  } while (0)
