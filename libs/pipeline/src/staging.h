// The one way a RunXTool writes its --out folder: staged beside it and published on success
// (semslam/pipeline/staged_output.h).
#pragma once

#include <filesystem>

#include "semslam/pipeline/staged_output.h"
#include "semslam/pipeline/tool_context.h"

namespace semslam::pipeline {

// Calls `run(dir)` with dir = a fresh staging folder for `out` and publishes it as `out` when the
// result is OK; otherwise `out` stays as it was. `run` returns Status or Expected<T>. An empty
// `out` is passed through unstaged so the stage's own option check names the missing flag.
template <typename Fn>
auto RunStaged(const std::filesystem::path& out, const ToolContext& context, Fn&& run) -> decltype(run(out)) {
  if (out.empty()) return run(out);
  auto stage = StagedOutput::Begin(out, context.cleanup);
  if (!stage.ok()) return stage.status();
  auto result = run((*stage)->staging());
  if (!result.ok()) return result;
  if (Status s = (*stage)->Publish(); !s.ok()) return s;
  return result;
}

// `path` inside the staging folder `staging`, as it is named once published as `out` (paths a
// summary reports); other paths unchanged.
inline std::filesystem::path Unstaged(const std::filesystem::path& path, const std::filesystem::path& staging,
                                      const std::filesystem::path& out) {
  const std::filesystem::path rel = path.lexically_relative(staging);
  if (rel.empty() || *rel.begin() == "..") return path;
  return rel == "." ? out : out / rel;
}

}  // namespace semslam::pipeline
