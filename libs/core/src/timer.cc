#include "semslam/core/timer.h"

#include <algorithm>
#include <ctime>
#include <cmath>
#include <fstream>
#include <numeric>
#include <string>

namespace semslam {

double ProcessCpuSeconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

double Stopwatch::ElapsedSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void TimingStats::Add(const std::string& stage, double ms) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = samples_.find(stage);
  if (it == samples_.end()) {
    order_.push_back(stage);
    it = samples_.emplace(stage, std::vector<double>{}).first;
  }
  it->second.push_back(ms);
}

TimingSummary TimingStats::Summary(const std::string& stage) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = samples_.find(stage);
  if (it == samples_.end()) return {};
  return SummarizeDurations(it->second);
}

std::vector<std::string> TimingStats::Stages() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return order_;
}

TimingSummary SummarizeDurations(std::vector<double> ms) {
  TimingSummary s;
  if (ms.empty()) return s;
  std::sort(ms.begin(), ms.end());
  s.count = ms.size();
  s.total_ms = std::accumulate(ms.begin(), ms.end(), 0.0);
  s.mean_ms = s.total_ms / static_cast<double>(s.count);
  const size_t n = ms.size();
  s.median_ms = n % 2 ? ms[n / 2] : 0.5 * (ms[n / 2 - 1] + ms[n / 2]);
  const size_t p95 = static_cast<size_t>(std::ceil(0.95 * static_cast<double>(n))) - 1;
  s.p95_ms = ms[std::min(p95, n - 1)];
  s.min_ms = ms.front();
  s.max_ms = ms.back();
  return s;
}

size_t PeakRssBytes() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmHWM:", 0) == 0) {
      try {
        return static_cast<size_t>(std::stoull(line.substr(6))) * 1024;
      } catch (...) {
        return 0;
      }
    }
  }
  return 0;
}

}  // namespace semslam
