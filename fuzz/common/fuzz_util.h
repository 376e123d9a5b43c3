// Helpers shared by the fuzz targets (fuzz/targets/*.cc): a per-process scratch folder for
// readers that take a path, the split of one input into several files, and a check that aborts
// (so that libFuzzer and the replay driver report it) when a reader breaks its own contract.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "semslam/core/status.h"

namespace semslam::fuzz {

// The separator between the files of one multi-file input (a dataset folder, a COLMAP model):
// a line holding only "@@@@". fuzz/README.md documents the part order of each target.
inline constexpr std::string_view kPartSeparator = "\n@@@@\n";

// Scratch folder of this process: $SEMSLAM_FUZZ_TMP, else /dev/shm when writable, else
// $TMPDIR, else /tmp; named semslam-fuzz-<pid>. Created on first use, removed at exit.
const std::filesystem::path& ScratchDir();

// Writes `bytes` to ScratchDir()/name (replacing it) and returns the path.
std::filesystem::path WriteScratchFile(const std::string& name, std::string_view bytes);
std::filesystem::path WriteScratchFile(const std::string& name, const uint8_t* data, size_t size);

// An empty folder ScratchDir()/name (whatever the previous input left there is removed).
std::filesystem::path FreshScratchFolder(const std::string& name);

// Writes `bytes` to `path`, creating its parent folders.
void WriteFile(const std::filesystem::path& path, std::string_view bytes);

// Splits the input at kPartSeparator into at most `max_parts` parts (the last part keeps any
// further separators).
std::vector<std::string_view> SplitParts(const uint8_t* data, size_t size, size_t max_parts);

// With SEMSLAM_FUZZ_VERBOSE set, prints what a reader returned (to check that seeds parse).
void Report(const char* reader, const Status& status);
template <typename T>
void Report(const char* reader, const Expected<T>& result) {
  Report(reader, result.ok() ? Status::Ok() : result.status());
}

// Aborts with a message on stderr naming the broken contract.
[[noreturn]] void ContractViolated(const char* what, const char* file, int line);

}  // namespace semslam::fuzz

#define SEMSLAM_FUZZ_CHECK(cond) \
  ((cond) ? (void)0 : ::semslam::fuzz::ContractViolated(#cond, __FILE__, __LINE__))
