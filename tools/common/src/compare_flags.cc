// --compare / --baseline / --max_regression of the eval tools (tool_common.h). Its own object
// file, so a tool without --compare links none of the comparison code.
#include <algorithm>
#include <iostream>

#include "semslam/tools/tool_common.h"

namespace semslam::tools {

Status CompareFlags::Check() const {
  if (compare.empty() && !baseline.empty())
    return InvalidArgument("--baseline needs --compare (it gates a comparison of earlier results)");
  if (compare.empty() && max_regression_pct != CompareFlags{}.max_regression_pct)
    return InvalidArgument("--max_regression needs --compare and --baseline");
  return Status::Ok();
}

void AddCompareFlags(CLI::App& app, CompareFlags* flags, const std::string& compare_help) {
  app.add_option("--compare", flags->compare, compare_help);
  app.add_option("--baseline", flags->baseline,
                 "with --compare: the compare_table.json of an earlier --compare; exit 4 naming each method, sequence and "
                 "metric that got worse by more than --max_regression");
  app.add_option("--max_regression", flags->max_regression_pct,
                 "with --baseline: allowed worsening in percent of the baseline value")
      ->capture_default_str();
}

int ExitComparison(const ToolMain& tool, const Expected<io::ComparisonSummary>& summary,
                   const std::filesystem::path& baseline, const std::filesystem::path& out_dir) {
  if (!summary.ok() || !summary->gate || summary->gate->passed) return tool.Exit(summary);
  const std::string& name = tool.context().tool;
  for (const auto& line : summary->gate->failures) std::cerr << name << ": regression: " << line << "\n";
  std::cerr << name << ": error: the regression gate failed (" << summary->gate->failures.size()
            << " finding(s) against " << baseline.string() << "); the comparison is in " << out_dir.string() << "\n";
  return kRegressionExitCode;
}

int RunCompareRunsMode(const ToolMain& tool, const pipeline::RunTableSpec& spec, const CompareFlags& flags,
                       const std::filesystem::path& out_dir, const std::vector<std::string>& table_formats) {
  pipeline::RunCompareOptions c;
  c.run_dirs.assign(flags.compare.begin(), flags.compare.end());
  c.out_dir = out_dir;
  c.table_formats = table_formats;
  // compare_table.json always: it is what a later --baseline reads.
  if (std::find(c.table_formats.begin(), c.table_formats.end(), "json") == c.table_formats.end())
    c.table_formats.push_back("json");
  c.baseline = flags.baseline;
  c.max_regression_pct = flags.max_regression_pct;
  return ExitComparison(tool, pipeline::RunCompareRunsTool(spec, c, tool.context()), c.baseline, c.out_dir);
}

}  // namespace semslam::tools
