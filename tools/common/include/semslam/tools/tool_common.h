// Helpers for the thin tool mains: parse CLI -> Options (over an optional --config file) -> call
// one pipeline::RunXTool() -> map errors to exit codes (0 ok, 1 algorithm failed, 2 bad usage /
// bad input, 3 I/O error, 128 + signal when interrupted; docs/reliability.md).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "semslam/core/status.h"
#include "semslam/io/table_regression.h"
#include "semslam/pipeline/compare_runs.h"
#include "semslam/pipeline/options_codec.h"
#include "semslam/pipeline/staged_output.h"
#include "semslam/pipeline/tool_context.h"

namespace semslam::tools {

// Every tool's main():   int main(int argc, char** argv) { return tools::GuardedMain("fuse_tsdf", argc, argv, Main); }
// Runs `body` with the process-level guarantees of every tool: SIGINT / SIGTERM / SIGHUP remove
// the run's staged output (ProcessCleanup()) and exit 128 + signal with one line on stderr; SIGXFSZ
// is ignored so a write over the file-size limit fails as an I/O error (exit 3); no exception
// escapes (std::bad_alloc -> "out of memory", exit 1; other exceptions -> exit 1 naming them).
int GuardedMain(const char* tool, int argc, char** argv, int (*body)(int, char**));

// The process's interruption clean-up registry (one per process: signals are process-wide).
pipeline::InterruptCleanup& ProcessCleanup();

struct CommonFlags {
  std::string log_level = "info";
  bool quiet = false;
};

// Adds --log_level and --quiet.
void AddCommonFlags(CLI::App& app, CommonFlags* flags);
// Applies the log level; returns an error for an unknown level.
Status ApplyCommonFlags(const CommonFlags& flags);

// Prints "<tool>: error: <message>" on stderr (nothing for OK) and returns the exit code.
int ReportStatus(const std::string& tool, const Status& status);

// Parses argv with CLI11; on --help or a parse error returns the exit code to use (0 for help,
// 2 for bad usage), otherwise -1 to continue. Unsigned options reject negative values (CLI11 would
// wrap them), and an unknown argument is reported by name even when a required one is missing.
int ParseOrExit(CLI::App& app, int argc, char** argv);

std::string CommandLine(int argc, char** argv);
// The value of --config FILE / --config=FILE in argv (empty when absent).
std::filesystem::path FindConfigArgument(int argc, char** argv);

void WarnDeprecated(const std::string& old_flag, const std::string& new_flag);

// Registers `old_flag` as a hidden alias of `new_flag` bound to the same variable: it still works
// for one release and prints "warning: --old is deprecated, use --new" on stderr when given.
template <typename T>
CLI::Option* AddDeprecatedAlias(CLI::App& app, const std::string& old_flag, const std::string& new_flag, T& variable) {
  return app.add_option(old_flag, variable)->group("")->each([old_flag, new_flag](const std::string&) {
    WarnDeprecated(old_flag, new_flag);
  });
}
// One tool invocation: its name, argv, the --config file and the common flags.
//   tools::ToolMain tool("fuse_tsdf", argc, argv);
//   mapping::FuseTsdfOptions o;
//   if (Status s = tool.PreloadConfig(&o); !s.ok()) return tool.Fail(s);   // before binding flags
//   CLI::App app{...};  tool.AddStandardFlags(app);  ...bind flags to o...
//   if (const int code = tool.Parse(app); code >= 0) return code;
//   return tool.Exit(pipeline::RunFuseTsdfTool(o, tool.context()));
class ToolMain {
 public:
  ToolMain(std::string tool, int argc, char** argv);
  ToolMain(const ToolMain&) = delete;
  ToolMain& operator=(const ToolMain&) = delete;
  ~ToolMain();

  // Loads --config (if given) into *options, so the flags bound afterwards start from its values
  // and override them when given.
  template <typename Options>
  Status PreloadConfig(Options* options) const {
    if (context_.config.empty()) return Status::Ok();
    return pipeline::LoadConfig(context_.config, options);
  }
  // --config, --log_level, --quiet.
  void AddStandardFlags(CLI::App& app);
  // ParseOrExit, then applies the common flags; -1 to continue, else the exit code.
  int Parse(CLI::App& app);

  const pipeline::ToolContext& context() const { return context_; }
  bool quiet() const { return common_.quiet; }
  int Fail(const Status& status) const { return ReportStatus(context_.tool, status); }
  int Exit(const Status& status) const { return ReportStatus(context_.tool, status); }
  template <typename T>
  int Exit(const Expected<T>& result) const {
    return ReportStatus(context_.tool, result.status());
  }

 private:
  pipeline::ToolContext context_;
  CommonFlags common_;
  int argc_;
  char** argv_;
  std::string config_flag_;
  const char* previous_name_ = nullptr;  // the process's tool name before this ToolMain
};

// --compare / --baseline / --max_regression of the eval tools (eval_ate, eval_completeness,
// eval_objects, mvs_depth): one set of flags, one exit path.
struct CompareFlags {
  std::vector<std::string> compare;
  std::string baseline;
  double max_regression_pct = 10.0;
  // --baseline or a non-default --max_regression without --compare is bad usage.
  Status Check() const;
};
// Adds the three flags; `compare_help` says what --compare takes.
void AddCompareFlags(CLI::App& app, CompareFlags* flags, const std::string& compare_help);

// Exit code of a regression gate that failed (docs/reliability.md): the comparison itself is complete.
constexpr int kRegressionExitCode = 4;
// The exit of a --compare: an error or a passed gate as ReportStatus; a failed gate prints
// "<tool>: regression: <finding>" per finding (method, sequence, metric; io::RegressionReport::FailureLines)
// and one error line on stderr, and returns kRegressionExitCode.
int ExitComparison(const ToolMain& tool, const Expected<io::ComparisonSummary>& summary,
                   const std::filesystem::path& baseline, const std::filesystem::path& out_dir);
// pipeline::RunCompareRunsTool(spec) with the flags, --out and --table_formats, then ExitComparison.
int RunCompareRunsMode(const ToolMain& tool, const pipeline::RunTableSpec& spec, const CompareFlags& flags,
                       const std::filesystem::path& out_dir, const std::vector<std::string>& table_formats);

}  // namespace semslam::tools
