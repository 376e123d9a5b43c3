#include "semslam/tools/tool_common.h"

#include <pthread.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>
#include <chrono>
#include <filesystem>
#include <new>
#include <set>
#include <thread>

#include <spdlog/sinks/stdout_color_sinks.h>

#include "semslam/core/logging.h"

namespace semslam::tools {
namespace {

// The running tool's name, for the signal thread and the terminate handler (set by GuardedMain,
// refined by ToolMain, e.g. "dataset synth").
std::atomic<const char*> g_tool_name{"semslam"};

sigset_t InterruptSignals() {
  sigset_t set;
  sigemptyset(&set);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&set, sig);
  return set;
}

// Parking the process's other threads before the clean-up, so none of them writes into (or
// re-creates) the staging folder while it is removed. The handler only counts and sleeps.
const int kParkSignal = SIGRTMIN + 3;
std::atomic<int> g_parked{0};

void ParkThisThread(int) {
  g_parked.fetch_add(1);
  for (;;) pause();
}

void ParkOtherThreads() {
  struct sigaction sa {};
  sa.sa_handler = ParkThisThread;
  sigemptyset(&sa.sa_mask);
  sigaction(kParkSignal, &sa, nullptr);
  const long self = syscall(SYS_gettid);
  std::set<long> signaled;
  // Twice over /proc/self/task: a thread started while the first round ran is parked by the second.
  for (int round = 0; round < 2; ++round) {
    std::error_code ec;
    for (std::filesystem::directory_iterator it("/proc/self/task", ec), end; !ec && it != end; it.increment(ec)) {
      const long tid = std::atol(it->path().filename().c_str());
      if (tid <= 0 || tid == self || signaled.count(tid)) continue;
      if (syscall(SYS_tgkill, static_cast<long>(getpid()), tid, kParkSignal) == 0) signaled.insert(tid);
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(500);
    while (g_parked.load() < static_cast<int>(signaled.size()) && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

// Waits for SIGINT / SIGTERM / SIGHUP (blocked in every thread) and ends the process cleanly: the
// other threads are parked, the staged output is removed, one line says so, exit 128 + signal.
void WaitForInterrupt(sigset_t set) {
  int sig = 0;
  if (sigwait(&set, &sig) != 0) return;
  // Watchdog: a thread parked inside the allocator could block the clean-up below; rather than
  // hang, the process then ends by SIGALRM after 10 s.
  alarm(10);
  {
    // A publish in progress finishes first (it holds the registry); then nothing else may run.
    auto held = ProcessCleanup().Hold();
    ParkOtherThreads();
  }
  size_t removed = 0;
  const auto held = ProcessCleanup().RunAll(&removed);  // held until _exit: no publish starts
  const char* name = sigabbrev_np(sig);
  std::fprintf(stderr, "%s: interrupted by SIG%s%s\n", g_tool_name.load(), name ? name : "NAL",
               removed ? "; its partial output was removed, --out is unchanged" : "");
  std::fflush(stderr);
  _exit(128 + sig);
}

// An exception escaping a worker thread (or noexcept code) ends here instead of abort().
[[noreturn]] void Terminate() {
  std::string what = "unknown exception";
  if (const std::exception_ptr e = std::current_exception()) {
    try {
      std::rethrow_exception(e);
    } catch (const std::bad_alloc&) {
      what = "out of memory";
    } catch (const std::exception& ex) {
      what = ex.what();
    } catch (...) {
    }
  } else {
    what = "std::terminate without an exception";
  }
  const auto held = ProcessCleanup().RunAll(nullptr);
  std::fprintf(stderr, "%s: internal error: %s\n", g_tool_name.load(), what.c_str());
  std::fflush(stderr);
  _exit(1);
}

void InstallProcessGuards() {
  std::signal(SIGXFSZ, SIG_IGN);  // an oversized write then fails with EFBIG: an I/O error, exit 3
  const sigset_t set = InterruptSignals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);  // before any thread starts, so every thread inherits it
  std::thread(WaitForInterrupt, set).detach();
  std::set_terminate(Terminate);
}

// Unsigned options: CLI11 converts "-3" to 2^64-3; reject negatives by name instead.
void RejectNegativeUnsigned(CLI::App& app) {
  const CLI::Validator non_negative(
      [](std::string& value) {
        return !value.empty() && value[0] == '-' ? "value " + value + " is negative; expected a count >= 0"
                                                 : std::string();
      },
      "", "non-negative");
  for (CLI::Option* opt : app.get_options())
    if (opt->get_type_name() == "UINT") opt->check(non_negative);
  for (CLI::App* sub : app.get_subcommands({})) RejectNegativeUnsigned(*sub);
}

// The arguments CLI11 could not place, in this app and its subcommands.
std::string UnknownArguments(CLI::App& app) {
  std::string out;
  for (const std::string& a : app.remaining(true)) out += (out.empty() ? "'" : ", '") + a + "'";
  return out;
}

}  // namespace

pipeline::InterruptCleanup& ProcessCleanup() {
  static pipeline::InterruptCleanup cleanup;
  return cleanup;
}

int GuardedMain(const char* tool, int argc, char** argv, int (*body)(int, char**)) {
  g_tool_name = tool;
  InstallProcessGuards();
  try {
    return body(argc, argv);
  } catch (const std::bad_alloc&) {
    std::cerr << tool << ": error: out of memory" << std::endl;
  } catch (const CheckError& e) {
    std::cerr << tool << ": internal error: " << e.what() << std::endl;
  } catch (const std::exception& e) {
    std::cerr << tool << ": error: " << e.what() << std::endl;
  } catch (...) {
    std::cerr << tool << ": error: unknown exception" << std::endl;
  }
  return 1;
}

void AddCommonFlags(CLI::App& app, CommonFlags* flags) {
  app.add_option("--log_level", flags->log_level, "trace, debug, info, warn, error or off")->capture_default_str();
  app.add_flag("--quiet", flags->quiet, "only print warnings and errors");
}

Status ApplyCommonFlags(const CommonFlags& flags) {
  // Log lines (progress, warnings, errors) go to stderr; stdout carries only a tool's results.
  static const auto logger = [] {
    auto l = spdlog::stderr_color_mt("semslam");
    spdlog::set_default_logger(l);
    return l;
  }();
  (void)logger;
  spdlog::set_pattern("%^[%l]%$ %v");
  return SetLogLevel(flags.quiet ? "warn" : flags.log_level);
}

int ReportStatus(const std::string& tool, const Status& status) {
  if (status.ok()) return 0;
  std::cerr << tool << ": error: " << status.message() << std::endl;
  return ExitCodeFor(status);
}

int ParseOrExit(CLI::App& app, int argc, char** argv) {
  RejectNegativeUnsigned(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 checks required options and subcommands before it reports extras: name the unknown
    // argument first, as it is usually the cause ("--nosuch" swallowed the value of "--out").
    const std::string unknown = e.get_exit_code() == 0 ? std::string() : UnknownArguments(app);
    if (!unknown.empty()) {
      std::cerr << g_tool_name.load() << ": error: unknown argument " << unknown
                << " (run with --help for the options)" << std::endl;
      return 2;
    }
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::cerr << g_tool_name.load() << ": error: " << e.what() << " (run with --help for the options)" << std::endl;
    return 2;
  }
  return -1;
}

void WarnDeprecated(const std::string& old_flag, const std::string& new_flag) {
  std::cerr << "warning: " << old_flag << " is deprecated, use " << new_flag << std::endl;
}

std::string CommandLine(int argc, char** argv) {
  std::string out;
  for (int i = 0; i < argc; ++i) {
    if (i) out += ' ';
    out += argv[i];
  }
  return out;
}

std::filesystem::path FindConfigArgument(int argc, char** argv) {
  static constexpr char kFlag[] = "--config";
  static constexpr size_t kLen = sizeof(kFlag) - 1;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    if (std::strcmp(a, "--") == 0) break;
    if (std::strcmp(a, kFlag) == 0) return i + 1 < argc ? std::filesystem::path(argv[i + 1]) : std::filesystem::path();
    if (std::strncmp(a, kFlag, kLen) == 0 && a[kLen] == '=') return std::filesystem::path(a + kLen + 1);
  }
  return {};
}

ToolMain::ToolMain(std::string tool, int argc, char** argv) : argc_(argc), argv_(argv) {
  context_.tool = std::move(tool);
  context_.command_line = CommandLine(argc, argv);
  context_.config = FindConfigArgument(argc, argv);
  context_.cleanup = &ProcessCleanup();
  previous_name_ = g_tool_name.exchange(context_.tool.c_str());
}

ToolMain::~ToolMain() { g_tool_name = previous_name_; }

void ToolMain::AddStandardFlags(CLI::App& app) {
  app.add_option("--config", config_flag_,
                 "YAML or JSON options file (keys as in run.json's \"options\"); flags given on the command line "
                 "override it");
  AddCommonFlags(app, &common_);
}

int ToolMain::Parse(CLI::App& app) {
  if (const int code = ParseOrExit(app, argc_, argv_); code >= 0) return code;
  context_.quiet = common_.quiet;
  if (Status s = ApplyCommonFlags(common_); !s.ok()) return Fail(s);
  return -1;
}

}  // namespace semslam::tools
