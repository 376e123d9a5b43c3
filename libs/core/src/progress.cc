#include "semslam/core/progress.h"

#include <cstdio>
#include <memory>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

namespace semslam {

namespace {

// The rate part of a progress line: items per second, or seconds per item below one per second
// ("0.0/s" says nothing about a 25 s step); none from fewer than two items or under 50 ms, where
// the count is too small or the clock too coarse for a rate.
std::string FormatRate(const ProgressInfo& p) {
  if (p.done < 2 || p.elapsed_s < 0.05 || !(p.rate_per_s > 0)) return "";
  if (p.rate_per_s >= 1.0) return fmt::format("  {:.1f}/s", p.rate_per_s);
  return fmt::format("  {:.1f} s each", 1.0 / p.rate_per_s);
}

}  // namespace

std::string FormatProgress(const ProgressInfo& p) {
  std::string out = p.total > 0 ? fmt::format("[{}/{}] {}", p.done, p.total, p.label)
                                : fmt::format("[{}] {}", p.done, p.label);
  out += FormatRate(p);
  if (p.total > 0 && p.done < p.total) out += fmt::format("  ETA {:.0f} s", p.eta_s);
  if (p.total > 0 && p.done >= p.total) out += fmt::format("  done in {:.1f} s", p.elapsed_s);
  return out;
}

ProgressCallback LogProgress(double min_interval_s) {
  auto last = std::make_shared<double>(-1e9);
  return [last, min_interval_s](const ProgressInfo& p) {
    const bool final_step = p.total > 0 && p.done >= p.total;
    if (final_step || p.elapsed_s - *last >= min_interval_s) {
      *last = p.elapsed_s;
      spdlog::info("{}", FormatProgress(p));
    }
    return true;
  };
}

ProgressCallback SilentProgress() {
  return [](const ProgressInfo&) { return true; };
}

Progress::Progress(std::string label, size_t total, ProgressCallback callback)
    : label_(std::move(label)), total_(total), callback_(std::move(callback)),
      start_(std::chrono::steady_clock::now()) {}

bool Progress::Step(size_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ += n;
  if (!callback_) return !cancelled_;
  ProgressInfo info;
  info.label = label_;
  info.done = done_;
  info.total = total_;
  info.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  info.rate_per_s = info.elapsed_s > 0 ? static_cast<double>(done_) / info.elapsed_s : 0.0;
  if (total_ > 0 && info.rate_per_s > 0 && done_ < total_)
    info.eta_s = static_cast<double>(total_ - done_) / info.rate_per_s;
  if (!callback_(info)) cancelled_ = true;
  return !cancelled_;
}

}  // namespace semslam
