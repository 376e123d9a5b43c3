#include "semslam/tools/tool_common.h"

#include <cstring>
#include <iostream>

#include "semslam/core/logging.h"

namespace semslam::tools {

void AddCommonFlags(CLI::App& app, CommonFlags* flags) {
  app.add_option("--log_level", flags->log_level, "trace, debug, info, warn, error or off")->capture_default_str();
  app.add_flag("--quiet", flags->quiet, "only print warnings and errors");
}

Status ApplyCommonFlags(const CommonFlags& flags) {
  spdlog::set_pattern("%^[%l]%$ %v");
  return SetLogLevel(flags.quiet ? "warn" : flags.log_level);
}

int ReportStatus(const std::string& tool, const Status& status) {
  if (status.ok()) return 0;
  std::cerr << tool << ": error: " << status.message() << std::endl;
  return ExitCodeFor(status);
}

int ParseOrExit(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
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
}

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
