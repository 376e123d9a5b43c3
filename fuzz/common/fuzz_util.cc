#include "fuzz_util.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <system_error>

#include "semslam/core/logging.h"

namespace semslam::fuzz {
namespace fs = std::filesystem;

namespace {

fs::path ScratchBase() {
  if (const char* d = std::getenv("SEMSLAM_FUZZ_TMP"); d != nullptr && *d != '\0') return d;
  if (access("/dev/shm", W_OK) == 0) return "/dev/shm";
  if (const char* d = std::getenv("TMPDIR"); d != nullptr && *d != '\0') return d;
  return "/tmp";
}

void RemoveScratch() {
  std::error_code ec;
  fs::remove_all(ScratchDir(), ec);
}

// Readers log warnings for bad lines: silence them, or a fuzzing run spends its time printing.
const bool kQuiet = [] {
  (void)SetLogLevel("off");
  return true;
}();

}  // namespace

const fs::path& ScratchDir() {
  // Never destroyed: RemoveScratch runs at exit, after the destructors of function statics
  // constructed before its registration.
  static const fs::path& dir = *[] {
    auto* d = new fs::path(ScratchBase() / ("semslam-fuzz-" + std::to_string(getpid())));
    std::error_code ec;
    fs::remove_all(*d, ec);
    fs::create_directories(*d, ec);
    if (ec) {
      std::fprintf(stderr, "fuzz: cannot create the scratch folder %s: %s\n", d->c_str(), ec.message().c_str());
      std::abort();
    }
    std::atexit(RemoveScratch);
    return d;
  }();
  return dir;
}

void WriteFile(const fs::path& path, std::string_view bytes) {
  std::error_code ec;
  fs::create_directories(path.parent_path(), ec);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
}

fs::path WriteScratchFile(const std::string& name, std::string_view bytes) {
  const fs::path p = ScratchDir() / name;
  WriteFile(p, bytes);
  return p;
}

fs::path WriteScratchFile(const std::string& name, const uint8_t* data, size_t size) {
  return WriteScratchFile(name, std::string_view(reinterpret_cast<const char*>(data), size));
}

fs::path FreshScratchFolder(const std::string& name) {
  const fs::path p = ScratchDir() / name;
  std::error_code ec;
  fs::remove_all(p, ec);
  fs::create_directories(p, ec);
  if (ec) {
    std::fprintf(stderr, "fuzz: cannot create %s: %s\n", p.c_str(), ec.message().c_str());
    std::abort();
  }
  return p;
}

std::vector<std::string_view> SplitParts(const uint8_t* data, size_t size, size_t max_parts) {
  std::string_view rest(reinterpret_cast<const char*>(data), size);
  std::vector<std::string_view> parts;
  while (parts.size() + 1 < max_parts) {
    const size_t at = rest.find(kPartSeparator);
    if (at == std::string_view::npos) break;
    parts.push_back(rest.substr(0, at));
    rest.remove_prefix(at + kPartSeparator.size());
  }
  parts.push_back(rest);
  return parts;
}

void Report(const char* reader, const Status& status) {
  static const bool verbose = std::getenv("SEMSLAM_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "fuzz: %s: %s\n", reader, status.ok() ? "ok" : status.ToString().c_str());
}

void ContractViolated(const char* what, const char* file, int line) {
  std::fprintf(stderr, "fuzz: contract violated at %s:%d: %s\n", file, line, what);
  std::abort();
}

}  // namespace semslam::fuzz
