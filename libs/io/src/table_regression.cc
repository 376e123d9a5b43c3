#include "semslam/io/table_regression.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

namespace semslam::io {
namespace {

// Index of `name` in the table's columns, or -1.
int RegressionColumnIndex(const ResultTable& t, const std::string& name) {
  const auto& c = t.columns();
  for (size_t i = 0; i < c.size(); ++i)
    if (c[i] == name) return static_cast<int>(i);
  return -1;
}

std::string RegressionCellText(const TableCell& c) {
  if (std::holds_alternative<std::string>(c)) return std::get<std::string>(c);
  if (std::holds_alternative<int64_t>(c)) return std::to_string(std::get<int64_t>(c));
  if (std::holds_alternative<double>(c)) {
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.17g", std::get<double>(c));
    return buf;
  }
  return "";
}

// The cell as a number; NaN when empty or not a number.
double RegressionCellValue(const TableCell& c) {
  if (std::holds_alternative<double>(c)) return std::get<double>(c);
  if (std::holds_alternative<int64_t>(c)) return static_cast<double>(std::get<int64_t>(c));
  return std::numeric_limits<double>::quiet_NaN();
}

// Row key -> row index; an error names the table and the repeated key.
Expected<std::map<std::string, size_t>> RegressionRowsByKey(const ResultTable& t, const std::vector<int>& keys,
                                                            const std::vector<std::string>& key_names,
                                                            const char* which) {
  std::map<std::string, size_t> rows;
  for (size_t r = 0; r < t.rows().size(); ++r) {
    std::string key;
    for (size_t k = 0; k < keys.size(); ++k)
      key += (k ? ", " : "") + key_names[k] + "=" + RegressionCellText(t.rows()[r][static_cast<size_t>(keys[k])]);
    if (!rows.emplace(key, r).second)
      return InvalidArgument(std::string(which) + " table has two rows for " + key +
                             ": the gate matches rows by key, so each key must be unique");
  }
  return rows;
}

Expected<std::vector<int>> RegressionKeyColumns(const ResultTable& t, const std::vector<std::string>& names,
                                                const char* which) {
  std::vector<int> idx;
  for (const auto& n : names) {
    const int i = RegressionColumnIndex(t, n);
    if (i < 0) return InvalidArgument(std::string(which) + " table has no key column '" + n + "'");
    idx.push_back(i);
  }
  return idx;
}

struct GatedColumn {
  std::string name;
  int baseline_index = -1, current_index = -1;
  MetricDirection direction = MetricDirection::kLowerIsBetter;
};

Expected<std::vector<GatedColumn>> RegressionGatedColumns(const ResultTable& current, const ResultTable& baseline,
                                                          const std::vector<GatedMetric>& metrics) {
  std::vector<GatedColumn> out;
  for (size_t i = 0; i < baseline.columns().size(); ++i) {
    const std::string& name = baseline.columns()[i];
    for (const auto& m : metrics) {
      if (name.rfind(m.column_prefix, 0) != 0) continue;
      const int j = RegressionColumnIndex(current, name);
      if (j < 0)
        return InvalidArgument("the baseline's column '" + name +
                               "' is not in the new table (compare like with like: same metrics, same RPE delta)");
      out.push_back({name, static_cast<int>(i), j, m.direction});
      break;
    }
  }
  if (out.empty()) return InvalidArgument("the baseline table has none of the gated metric columns");
  return out;
}

}  // namespace

Status RegressionGateOptions::Check() const {
  if (key_columns.empty()) return InvalidArgument("regression gate: no key columns");
  if (metrics.empty()) return InvalidArgument("regression gate: no metrics");
  if (!std::isfinite(max_regression_pct) || max_regression_pct < 0)
    return InvalidArgument("--max_regression must be a finite percentage >= 0, got " + std::to_string(max_regression_pct));
  if (!std::isfinite(abs_tolerance) || abs_tolerance < 0)
    return InvalidArgument("regression gate: abs_tolerance must be finite and >= 0");
  return Status::Ok();
}

Expected<RegressionReport> CompareToBaseline(const ResultTable& current, const ResultTable& baseline,
                                             const RegressionGateOptions& options) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  SEMSLAM_ASSIGN_OR_RETURN(const std::vector<int> base_keys,
                           RegressionKeyColumns(baseline, options.key_columns, "the baseline"));
  SEMSLAM_ASSIGN_OR_RETURN(const std::vector<int> cur_keys, RegressionKeyColumns(current, options.key_columns, "the new"));
  SEMSLAM_ASSIGN_OR_RETURN(const auto base_rows, RegressionRowsByKey(baseline, base_keys, options.key_columns, "the baseline"));
  SEMSLAM_ASSIGN_OR_RETURN(const auto cur_rows, RegressionRowsByKey(current, cur_keys, options.key_columns, "the new"));
  SEMSLAM_ASSIGN_OR_RETURN(const std::vector<GatedColumn> columns,
                           RegressionGatedColumns(current, baseline, options.metrics));
  RegressionReport report;
  for (const auto& [key, r] : cur_rows)
    if (!base_rows.count(key)) report.new_rows.push_back(key);
  for (const auto& [key, br] : base_rows) {
    const auto it = cur_rows.find(key);
    if (it == cur_rows.end()) {
      report.missing_rows.push_back(key);
      continue;
    }
    ++report.rows_compared;
    for (const GatedColumn& c : columns) {
      const double b = RegressionCellValue(baseline.rows()[br][static_cast<size_t>(c.baseline_index)]);
      if (!std::isfinite(b)) continue;  // nothing to hold the new run to
      const double v = RegressionCellValue(current.rows()[it->second][static_cast<size_t>(c.current_index)]);
      ++report.values_compared;
      const double worse = c.direction == MetricDirection::kLowerIsBetter ? v - b : b - v;
      const double allowed = std::abs(b) * options.max_regression_pct / 100.0 + options.abs_tolerance;
      MetricRegression m{key, c.name, b, v, b != 0 ? 100.0 * worse / std::abs(b) : (worse > 0 ? HUGE_VAL : 0.0)};
      if (!std::isfinite(v)) {
        m.change_pct = std::numeric_limits<double>::quiet_NaN();
        report.regressions.push_back(m);
      } else if (worse > allowed) {
        report.regressions.push_back(m);
      } else if (-worse > allowed) {
        report.improvements.push_back(m);
      }
    }
  }
  return report;
}

std::vector<std::string> RegressionReport::FailureLines(double max_regression_pct) const {
  std::vector<std::string> lines;
  char buf[160];
  for (const auto& m : regressions) {
    if (std::isfinite(m.current)) {
      std::snprintf(buf, sizeof(buf), " %.6g -> %.6g (%+.1f %% worse, allowed %.1f %%)", m.baseline, m.current,
                    m.change_pct, max_regression_pct);
    } else {
      std::snprintf(buf, sizeof(buf), " %.6g -> no finite value", m.baseline);
    }
    lines.push_back(m.row + ": " + m.metric + buf);
  }
  for (const auto& k : missing_rows) lines.push_back(k + ": in the baseline, missing from the new results");
  return lines;
}

ResultTable RegressionReport::ToTable() const {
  ResultTable t({"row", "metric", "baseline", "current", "change_pct", "verdict"});
  t.title = "regression gate";
  auto add = [&](const MetricRegression& m, const char* verdict) {
    (void)t.AddRow({m.row, m.metric, m.baseline, m.current, m.change_pct, std::string(verdict)});
  };
  for (const auto& m : regressions) add(m, "regressed");
  for (const auto& m : improvements) add(m, "improved");
  for (const auto& k : missing_rows)
    (void)t.AddRow({k, std::string(""), std::monostate{}, std::monostate{}, std::monostate{}, std::string("missing")});
  return t;
}

namespace {

// <stem>.md/.csv/.tex and <stem>_table.json (the file a later --baseline reads).
Status ComparisonWriteTables(const ResultTable& table, const ComparisonOptions& o, const std::string& stem,
                             std::vector<std::filesystem::path>* written) {
  for (const auto& f : o.table_formats) {
    const std::filesystem::path p = o.out_dir / (f == "json" ? stem + "_table.json" : stem + "." + f);
    SEMSLAM_RETURN_IF_ERROR(table.Write(p));
    written->push_back(p);
  }
  return Status::Ok();
}

Expected<RegressionReport> ComparisonAgainstBaseline(const ResultTable& table, const ComparisonOptions& o) {
  auto baseline = ReadResultTableJson(o.baseline);
  if (!baseline.ok())
    return Status(baseline.status().code(), "--baseline " + baseline.status().message() +
                                                (o.baseline_hint.empty() ? "" : " (expected " + o.baseline_hint + ")"));
  auto report = CompareToBaseline(table, *baseline, o.gate);
  if (!report.ok())
    return Status(report.status().code(), "--baseline " + o.baseline.string() + ": " + report.status().message());
  return report;
}

}  // namespace

Status ComparisonOptions::Check() const {
  if (out_dir.empty()) return InvalidArgument("--out is required");
  for (const auto& f : table_formats)
    if (f != "md" && f != "csv" && f != "json" && f != "tex")
      return InvalidArgument("unknown table format '" + f + "' (expected md, csv, json, tex)");
  if (!baseline.empty()) return gate.Check();
  return Status::Ok();
}

Expected<ComparisonSummary> WriteComparison(const ResultTable& table, const ComparisonOptions& options) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  ComparisonSummary summary;
  summary.rows = table.rows().size();
  std::optional<RegressionReport> report;
  if (!options.baseline.empty()) {
    SEMSLAM_ASSIGN_OR_RETURN(report, ComparisonAgainstBaseline(table, options));
    ComparisonGate g;
    g.passed = report->passed();
    g.rows_compared = report->rows_compared;
    g.values_compared = report->values_compared;
    g.failures = report->FailureLines(options.gate.max_regression_pct);
    g.new_rows = report->new_rows;
    summary.gate = std::move(g);
  }
  std::error_code ec;
  std::filesystem::create_directories(options.out_dir, ec);
  if (ec) return IoError(options.out_dir.string() + ": cannot create the --out folder: " + ec.message());
  SEMSLAM_RETURN_IF_ERROR(ComparisonWriteTables(table, options, "compare", &summary.written));
  if (report) SEMSLAM_RETURN_IF_ERROR(ComparisonWriteTables(report->ToTable(), options, "regression", &summary.written));
  return summary;
}

}  // namespace semslam::io
