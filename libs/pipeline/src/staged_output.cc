#include "semslam/pipeline/staged_output.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "semslam/core/file_util.h"

namespace semslam::pipeline {
namespace {

namespace fs = std::filesystem;

std::string Pid() { return std::to_string(static_cast<long>(::getpid())); }

// --out as an absolute path naming the folder itself ("out/" and "a/./out" -> ".../a/out").
Expected<fs::path> NormalizeOut(const fs::path& out) {
  if (out.empty()) return InvalidArgument("--out is empty; name an output folder");
  std::error_code ec;
  fs::path abs = fs::absolute(out, ec).lexically_normal();
  if (ec) return InvalidArgument(out.string() + ": cannot resolve --out: " + ec.message());
  if (abs.filename().empty()) abs = abs.parent_path();
  if (abs.filename() == "." || abs.filename() == "..") abs = fs::weakly_canonical(abs, ec);
  if (ec || abs.filename().empty() || abs == abs.root_path())
    return InvalidArgument(out.string() + ": --out must name a folder below the file system root");
  return abs;
}

// A folder the run may replace: absent, empty, or a previous semslam output set.
Status CheckReplaceable(const fs::path& out) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(out, ec);
  if (!fs::exists(st)) return Status::Ok();
  if (!fs::is_directory(st))
    return InvalidArgument(out.string() + ": --out exists and is not a folder (a file or a link)");
  if (fs::is_empty(out, ec) || fs::exists(out / "run.json", ec)) return Status::Ok();
  return InvalidArgument(out.string() +
                         ": --out is a non-empty folder that holds no run.json (not a semslam output); refusing to "
                         "replace it: name a new or empty folder");
}

// The top-most missing ancestor of `dir` (empty when `dir` exists).
fs::path FirstMissingAncestor(const fs::path& dir) {
  std::error_code ec;
  fs::path missing;
  for (fs::path p = dir; !p.empty() && !fs::exists(p, ec); p = p.parent_path()) {
    missing = p;
    if (p == p.root_path()) break;
  }
  return missing;
}

// Staging folders and moved-aside output sets that a killed run (SIGKILL, power loss) left beside
// --out. Only called while holding the lock, so none of them belongs to a live run.
void RemoveStaleStaging(const fs::path& out) {
  const std::string partial = "." + out.filename().string() + ".partial-";
  const std::string old = "." + out.filename().string() + ".old-";
  std::error_code ec;
  for (fs::directory_iterator it(out.parent_path(), ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(partial, 0) == 0 || name.rfind(old, 0) == 0) {
      std::error_code rm;
      fs::remove_all(it->path(), rm);
    }
  }
}

// What an unpublished run leaves behind: its lock file, its staging folder and the (then empty)
// parent folders it created, innermost first, up to `created_parent`.
void RemoveLeftovers(const fs::path& lock, const fs::path& staging, const fs::path& out,
                     const fs::path& created_parent) {
  std::error_code ec;
  if (!lock.empty()) fs::remove(lock, ec);
  // On interruption the run's threads may still be writing into the folder: retry until it is gone.
  for (int attempt = 0; !staging.empty() && attempt < 10 && fs::exists(staging, ec); ++attempt)
    fs::remove_all(staging, ec);
  if (created_parent.empty()) return;
  for (fs::path p = out.parent_path(); p.string().size() >= created_parent.string().size(); p = p.parent_path())
    if (!fs::remove(p, ec)) break;
}

}  // namespace

InterruptCleanup::Id InterruptCleanup::Add(std::function<void()> action) {
  auto guard = Hold();
  actions_[next_] = std::move(action);
  return next_++;
}

void InterruptCleanup::Remove(Id id) {
  auto guard = Hold();
  actions_.erase(id);
}

std::unique_lock<std::recursive_mutex> InterruptCleanup::RunAll(size_t* ran) {
  auto guard = Hold();
  for (auto& [id, action] : actions_) action();
  if (ran) *ran = actions_.size();
  actions_.clear();
  return guard;
}

Expected<std::unique_ptr<StagedOutput>> StagedOutput::Begin(const fs::path& out, InterruptCleanup* cleanup) {
  SEMSLAM_ASSIGN_OR_RETURN(const fs::path abs, NormalizeOut(out));
  std::unique_ptr<StagedOutput> stage(new StagedOutput());
  stage->out_ = abs;
  stage->cleanup_ = cleanup;
  stage->created_parent_ = FirstMissingAncestor(abs.parent_path());
  SEMSLAM_RETURN_IF_ERROR(EnsureDirectory(abs.parent_path()));
  SEMSLAM_RETURN_IF_ERROR(stage->Lock());
  SEMSLAM_RETURN_IF_ERROR(CheckReplaceable(abs));
  RemoveStaleStaging(abs);
  SEMSLAM_RETURN_IF_ERROR(stage->CreateStaging());
  return stage;
}

Status StagedOutput::Lock() {
  lock_path_ = out_.parent_path() / ("." + out_.filename().string() + ".lock");
  // Retry when the file was unlinked by its previous holder between our open and our flock.
  for (int attempt = 0; attempt < 8; ++attempt) {
    const int fd = ::open(lock_path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) return IoError(lock_path_.string() + ": cannot create the lock file: " + std::strerror(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      char pid[32] = {0};
      const ssize_t n = ::pread(fd, pid, sizeof(pid) - 1, 0);
      ::close(fd);
      if (err != EWOULDBLOCK) return IoError(lock_path_.string() + ": cannot lock: " + std::strerror(err));
      const std::string holder = n > 0 ? " (pid " + std::string(pid, static_cast<size_t>(n)) + ")" : "";
      return InvalidArgument(out_.string() + ": another run" + holder + " is writing this --out folder (lock " +
                             lock_path_.string() + "); wait for it or choose another folder");
    }
    struct stat held {}, named {};
    if (::fstat(fd, &held) == 0 && ::stat(lock_path_.c_str(), &named) == 0 && held.st_ino == named.st_ino &&
        held.st_dev == named.st_dev) {
      const std::string pid = Pid();
      if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) < 0) {
        // The pid is only a hint in the refusal message of a concurrent run.
      }
      lock_fd_ = fd;
      return Status::Ok();
    }
    ::close(fd);
  }
  return IoError(lock_path_.string() + ": cannot acquire the lock (the file keeps being replaced)");
}

Status StagedOutput::CreateStaging() {
  staging_ = out_.parent_path() / ("." + out_.filename().string() + ".partial-" + Pid());
  std::error_code ec;
  fs::remove_all(staging_, ec);
  if (!fs::create_directory(staging_, ec) || ec)
    return IoError(staging_.string() + ": cannot create the staging folder: " + ec.message());
  if (cleanup_) {
    cleanup_id_ = cleanup_->Add([lock = lock_path_, staging = staging_, out = out_, created = created_parent_] {
      RemoveLeftovers(lock, staging, out, created);
    });
  }
  return Status::Ok();
}

Status StagedOutput::Publish() {
  SEMSLAM_CHECK_MSG(!published_, "StagedOutput published twice");
  std::unique_lock<std::recursive_mutex> guard;
  if (cleanup_) guard = cleanup_->Hold();
  std::error_code ec;
  const fs::path aside = out_.parent_path() / ("." + out_.filename().string() + ".old-" + Pid());
  const bool had_previous = fs::exists(fs::symlink_status(out_, ec));
  if (had_previous) {
    fs::rename(out_, aside, ec);
    if (ec) return IoError(out_.string() + ": cannot move the previous output aside: " + ec.message());
  }
  fs::rename(staging_, out_, ec);
  if (ec) {
    const std::string why = ec.message();
    if (had_previous) fs::rename(aside, out_, ec);
    return IoError("cannot publish " + staging_.string() + " as " + out_.string() + ": " + why);
  }
  published_ = true;
  if (cleanup_) cleanup_->Remove(cleanup_id_);
  if (had_previous) fs::remove_all(aside, ec);
  return Status::Ok();
}

StagedOutput::~StagedOutput() {
  if (cleanup_ && cleanup_id_ && !published_) cleanup_->Remove(cleanup_id_);
  // The lock file is unlinked while still locked; a run that opened it meanwhile re-opens (Lock()).
  const fs::path lock = lock_fd_ >= 0 ? lock_path_ : fs::path();
  if (published_)
    RemoveLeftovers(lock, {}, out_, {});
  else
    RemoveLeftovers(lock, staging_, out_, created_parent_);
  if (lock_fd_ >= 0) ::close(lock_fd_);
}

}  // namespace semslam::pipeline
