// eval_ate speed: (1) association, ours (heap over neighbouring stamps, O(n log n)) vs the
// literal associate.py algorithm (O(n*m) candidates, tuple sort, greedy) on the fr2/desk stamps
// (20,957 GT x 2,893 estimate) and on generated stamps; (2) whole-process wall time of eval_ate
// on fr2/desk (ORB-SLAM2 estimate, SE(3), all outputs) beside that of parse_trajectories, which
// only parses the same two files (its floor: process start + text parsing), median over P runs,
// and their ratio; (3) whole-process time and peak memory on a generated pair of N poses.
// Figures: docs/benchmarks.md.
//
//   eval_ate_bench [--data DIR] [--bin DIR] [--poses N (0: skip the generated pair)] [--reps R]
//                  [--process_reps P]
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "../../tests/eval_trajectory/naive_association.h"
#include "semslam/eval/association.h"
#include "semslam/io/trajectory_io.h"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

template <typename F>
double MedianSeconds(int reps, F&& f) {
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    const auto a = Clock::now();
    f();
    t.push_back(std::chrono::duration<double>(Clock::now() - a).count());
  }
  return Median(t);
}

void CompareAssociation(const std::string& label, const std::vector<int64_t>& gt, const std::vector<int64_t>& est,
                        int reps) {
  size_t ours_pairs = 0, naive_pairs = 0;
  const double ours = MedianSeconds(reps, [&] {
    ours_pairs = semslam::eval::AssociateStamps(gt, est, 0.02, 0.0, semslam::eval::StampArithmetic::kTumDouble).size();
  });
  const double naive = MedianSeconds(
      std::max(1, reps / 2), [&] { naive_pairs = semslam::testing::NaiveTumAssociate(gt, est, 0.02, 0.0).size(); });
  std::printf(
      "association %-34s gt %7zu est %7zu | ours %9.4f ms (%zu pairs) | associate.py algorithm %10.2f ms "
      "(%zu pairs) | ratio %.1fx%s\n",
      label.c_str(), gt.size(), est.size(), ours * 1e3, ours_pairs, naive * 1e3, naive_pairs, naive / ours,
      ours_pairs == naive_pairs ? "" : "  PAIR COUNT MISMATCH");
}

struct ProcessStats {
  int rc = -1;
  double wall_s = 0;
  double cpu_s = 0;  // user + system: what the process costs on an idle core (wall includes waiting)
  double peak_rss_mb = 0;
};

ProcessStats RunProcess(const std::vector<std::string>& args) {
  ProcessStats s;
  const auto a = Clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    // The tools' own output (summary lines, warnings) would drown the figures.
    const int null_fd = open("/dev/null", O_WRONLY);
    if (null_fd >= 0) {
      dup2(null_fd, STDOUT_FILENO);
      dup2(null_fd, STDERR_FILENO);
    }
    std::vector<char*> argv;
    for (const auto& x : args) argv.push_back(const_cast<char*>(x.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  struct rusage usage {};
  wait4(pid, &status, 0, &usage);
  s.wall_s = std::chrono::duration<double>(Clock::now() - a).count();
  s.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  s.peak_rss_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;  // KiB on Linux
  s.cpu_s = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
            1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  return s;
}

void WriteGeneratedPair(const fs::path& dir, size_t n) {
  std::mt19937 rng(1);
  std::normal_distribution<double> g(0, 0.01);
  std::ofstream gt(dir / "gt.txt"), est(dir / "est.txt");
  gt << "# generated GT, 100 Hz\n";
  est << "# generated estimate, 100 Hz, stamps shifted by 3 ms\n";
  char buf[256];
  for (size_t i = 0; i < n; ++i) {
    const double t = 1000.0 + static_cast<double>(i) * 0.01;
    const double x = 5 * std::cos(t * 0.05), y = 3 * std::sin(t * 0.11), z = 1 + 0.2 * std::sin(t * 0.3);
    std::snprintf(buf, sizeof(buf), "%.6f %.6f %.6f %.6f 0 0 %.6f %.6f\n", t, x, y, z, std::sin(t * 0.01),
                  std::cos(t * 0.01));
    gt << buf;
    std::snprintf(buf, sizeof(buf), "%.6f %.6f %.6f %.6f 0 0 %.6f %.6f\n", t + 0.003, x + g(rng), y + g(rng),
                  z + g(rng), std::sin(t * 0.01), std::cos(t * 0.01));
    est << buf;
  }
}

// eval_ate's whole process on fr2/desk next to parse_trajectories on the same two files.
void WholeProcessFr2Desk(const std::string& tool, const std::string& parser, const fs::path& data,
                         const fs::path& scratch, int reps) {
  const std::string gt = (data / "fr2_desk_groundtruth.txt").string(), est = (data / "fr2_desk_ORB.txt").string();
  const std::vector<std::string> eval_args = {tool,    "--gt",  gt,      "--est",  est, "--align", "se3", "--duplicate_stamps",
                                              "last", "--quiet", "--out", (scratch / "fr2").string()};
  const std::vector<std::string> parse_args = {parser, gt, est};
  const bool have_parser = fs::exists(parser);
  std::vector<double> wall, cpu, rss, parse_wall, parse_cpu;
  for (int r = 0; r < reps; ++r) {  // interleaved, so both see the same machine load
    const auto s = RunProcess(eval_args);
    if (s.rc != 0) std::printf("eval_ate failed on fr2/desk (exit %d)\n", s.rc);
    wall.push_back(s.wall_s);
    cpu.push_back(s.cpu_s);
    rss.push_back(s.peak_rss_mb);
    if (!have_parser) continue;
    const auto p = RunProcess(parse_args);
    if (p.rc != 0) std::printf("parse_trajectories failed on fr2/desk (exit %d)\n", p.rc);
    parse_wall.push_back(p.wall_s);
    parse_cpu.push_back(p.cpu_s);
  }
  std::printf("whole process fr2/desk (20,957 GT / 2,893 est poses, se3, all outputs), medians of %d runs:\n", reps);
  std::printf("  eval_ate            %7.1f ms wall %7.1f ms CPU, peak RSS %.1f MiB\n", Median(wall) * 1e3,
              Median(cpu) * 1e3, Median(rss));
  if (!have_parser) {
    std::printf("  %s not built: no parse-only floor\n", parser.c_str());
    return;
  }
  std::printf("  parse_trajectories  %7.1f ms wall %7.1f ms CPU (parses the two files, nothing else)\n",
              Median(parse_wall) * 1e3, Median(parse_cpu) * 1e3);
  std::printf("  ratio eval_ate / parse_trajectories: %.2fx wall, %.2fx CPU\n", Median(wall) / Median(parse_wall),
              Median(cpu) / Median(parse_cpu));
}

}  // namespace

int main(int argc, char** argv) {
  fs::path data = fs::path(SEMSLAM_BENCH_DATA_DIR) / "trajectories/evo_test_data";
  fs::path bin = SEMSLAM_BENCH_BIN_DIR;
  size_t poses = 1000000;
  int reps = 5;
  int process_reps = 21;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--data")
      data = argv[i + 1];
    else if (k == "--bin")
      bin = argv[i + 1];
    else if (k == "--poses")
      poses = std::stoul(argv[i + 1]);
    else if (k == "--reps")
      reps = std::stoi(argv[i + 1]);
    else if (k == "--process_reps")
      process_reps = std::stoi(argv[i + 1]);
  }
  std::printf("eval_ate benchmark (medians of %d runs; peer = the associate.py algorithm, literal, in C++)\n", reps);

  // (1) Association.
  semslam::io::TrajectoryReadOptions ro;
  ro.duplicate_stamps = semslam::io::DuplicateStamps::kKeepFirst;
  auto gt = semslam::io::ReadTrajectory(data / "fr2_desk_groundtruth.txt", ro);
  auto est = semslam::io::ReadTrajectory(data / "fr2_desk_ORB.txt", ro);
  if (gt.ok() && est.ok()) {
    CompareAssociation("fr2/desk GT x ORB", gt->stamps(), est->stamps(), reps);
  } else {
    std::printf("fr2/desk not available (%s): skipped\n", (gt.ok() ? est.status() : gt.status()).message().c_str());
  }
  for (size_t n : {2000, 8000, 32000}) {
    std::vector<int64_t> a, b;
    for (size_t i = 0; i < n; ++i) a.push_back(1000000000000LL + static_cast<int64_t>(i) * 10000000);  // 100 Hz
    for (size_t i = 0; i < n / 3; ++i) b.push_back(1000000000000LL + static_cast<int64_t>(i) * 33333000 + 1000);
    CompareAssociation("generated 100 Hz x 30 Hz", a, b, reps);
  }

  // (2) Whole process.
  const std::string tool = (bin / "eval_ate").string();
  if (!fs::exists(tool)) {
    std::printf("%s not built: whole-process timings skipped\n", tool.c_str());
    return 0;
  }
  const fs::path scratch = fs::temp_directory_path() / ("eval_ate_bench_" + std::to_string(getpid()));
  fs::create_directories(scratch);
  if (gt.ok() && est.ok()) WholeProcessFr2Desk(tool, (bin / "parse_trajectories").string(), data, scratch, process_reps);
  if (poses == 0) {
    fs::remove_all(scratch);
    return 0;
  }
  std::printf("generating a pair of %zu poses...\n", poses);
  WriteGeneratedPair(scratch, poses);
  for (const char* align : {"se3", "sim3"}) {
    const auto s = RunProcess({tool, "--gt", (scratch / "gt.txt").string(), "--est", (scratch / "est.txt").string(),
                               "--align", align, "--quiet", "--out", (scratch / "big").string()});
    std::printf(
        "whole process generated %zu + %zu poses, --align %s (all outputs): exit %d, %.3f s, peak RSS %.1f MiB\n",
        poses, poses, align, s.rc, s.wall_s, s.peak_rss_mb);
  }
  {
    std::vector<int64_t> a, b;
    auto g = semslam::io::ReadTrajectory(scratch / "gt.txt");
    auto e = semslam::io::ReadTrajectory(scratch / "est.txt");
    if (g.ok() && e.ok()) {
      const double ours =
          MedianSeconds(3, [&] { (void)semslam::eval::AssociateStamps(g->stamps(), e->stamps(), 0.02, 0.0); });
      std::printf("association alone on the %zu-pose pair: %.3f s (naive would need %.1e candidate checks)\n", poses,
                  ours, static_cast<double>(poses) * static_cast<double>(poses));
    }
  }
  fs::remove_all(scratch);
  return 0;
}
