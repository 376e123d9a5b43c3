// Timers and timing statistics (per stage: count, mean, median, p95, total) and peak memory.
#pragma once

#include <chrono>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace semslam {

// CPU seconds the process has used so far, all threads (user + system; std::clock). The
// difference of two calls is a run's CPU time, beside a Stopwatch's wall time.
double ProcessCpuSeconds();

class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  void Restart() { start_ = std::chrono::steady_clock::now(); }
  double ElapsedSeconds() const;
  double ElapsedMs() const { return ElapsedSeconds() * 1e3; }

 private:
  std::chrono::steady_clock::time_point start_;
};

struct TimingSummary {
  size_t count = 0;
  double total_ms = 0, mean_ms = 0, median_ms = 0, p95_ms = 0, min_ms = 0, max_ms = 0;
};

// Collects durations per named stage; thread-safe.
class TimingStats {
 public:
  void Add(const std::string& stage, double ms);
  TimingSummary Summary(const std::string& stage) const;
  std::vector<std::string> Stages() const;  // in first-seen order

 private:
  mutable std::mutex mutex_;
  std::vector<std::string> order_;
  std::map<std::string, std::vector<double>> samples_;
};

// Adds its lifetime to `stats` under `stage` (no-op when stats is null).
class ScopedTimer {
 public:
  ScopedTimer(TimingStats* stats, std::string stage) : stats_(stats), stage_(std::move(stage)) {}
  ~ScopedTimer() {
    if (stats_ != nullptr) stats_->Add(stage_, watch_.ElapsedMs());
  }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

 private:
  TimingStats* stats_;
  std::string stage_;
  Stopwatch watch_;
};

TimingSummary SummarizeDurations(std::vector<double> ms);

// Peak resident set size of this process in bytes (VmHWM), 0 when unknown.
size_t PeakRssBytes();

}  // namespace semslam
