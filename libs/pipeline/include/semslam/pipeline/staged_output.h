// Run-level atomicity of a tool's --out folder (docs/reliability.md).
//
// A run writes into a staging folder beside --out (".<name>.partial-<pid>") and publishes it only
// when everything succeeded: the previous output set (if any) is moved aside, the staging folder is
// renamed to --out and the previous set is removed. So --out holds either the previous complete
// output or the new complete output, never a mix, and a failed or interrupted run leaves it as it
// was. A lock file beside --out (".<name>.lock", flock) refuses a second concurrent run into the
// same folder.
//
//   SEMSLAM_ASSIGN_OR_RETURN(auto stage, StagedOutput::Begin(o.out_dir, context.cleanup));
//   o.out_dir = stage->staging();            // the stage writes here
//   ... run, write outputs and run.json ...
//   SEMSLAM_RETURN_IF_ERROR(stage->Publish());
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>

#include "semslam/core/status.h"

namespace semslam::pipeline {

// Clean-up actions for an interrupted process: a tool main's signal thread calls RunAll() on
// SIGINT / SIGTERM and exits while holding the returned lock. Publishing holds the registry (Hold()) while it renames, so an
// interruption either happens before a publish (the staging folder is removed, --out unchanged) or
// after it (--out is complete).
class InterruptCleanup {
 public:
  using Id = uint64_t;
  Id Add(std::function<void()> action);
  void Remove(Id id);
  // Runs every registered action (and forgets it), setting *ran to how many ran. Returns the
  // registry's lock: while the caller holds it (until the process exits) no publish can start.
  std::unique_lock<std::recursive_mutex> RunAll(size_t* ran);
  std::unique_lock<std::recursive_mutex> Hold() { return std::unique_lock<std::recursive_mutex>(mutex_); }

 private:
  std::recursive_mutex mutex_;
  std::map<Id, std::function<void()>> actions_;
  Id next_ = 1;
};

class StagedOutput {
 public:
  // Locks --out against concurrent runs, removes stale staging folders of killed runs, and
  // creates an empty staging folder beside `out` (creating missing parent folders). Refuses an
  // `out` that is a file, or a non-empty folder that holds no run.json (not a semslam output set:
  // publishing would replace it). `cleanup` may be null (no interruption handling).
  static Expected<std::unique_ptr<StagedOutput>> Begin(const std::filesystem::path& out,
                                                       InterruptCleanup* cleanup);
  StagedOutput(const StagedOutput&) = delete;
  StagedOutput& operator=(const StagedOutput&) = delete;
  // Removes the staging folder (and parent folders Begin created) unless published; unlocks.
  ~StagedOutput();

  const std::filesystem::path& staging() const { return staging_; }
  // --out, absolute.
  const std::filesystem::path& out() const { return out_; }
  // Replaces --out by the staging folder. On error --out is left as it was.
  Status Publish();

 private:
  StagedOutput() = default;
  Status Lock();
  Status CreateStaging();

  std::filesystem::path out_;
  std::filesystem::path staging_;
  std::filesystem::path lock_path_;
  std::filesystem::path created_parent_;  // the top-most parent folder Begin created, if any
  int lock_fd_ = -1;
  bool published_ = false;
  InterruptCleanup* cleanup_ = nullptr;
  InterruptCleanup::Id cleanup_id_ = 0;
};

}  // namespace semslam::pipeline
