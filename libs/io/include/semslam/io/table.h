// One result table type written as Markdown, CSV, JSON and LaTeX (what papers and CI need).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "semslam/core/status.h"

namespace semslam::io {

using TableCell = std::variant<std::monostate, std::string, double, int64_t>;

class ResultTable {
 public:
  explicit ResultTable(std::vector<std::string> columns = {});

  const std::vector<std::string>& columns() const { return columns_; }
  const std::vector<std::vector<TableCell>>& rows() const { return rows_; }
  // Fails when the row's size differs from the number of columns.
  Status AddRow(std::vector<TableCell> row);
  // Significant decimals for doubles in text formats (JSON keeps full precision).
  void set_precision(int decimals) { precision_ = decimals; }
  std::string title;

  std::string ToMarkdown() const;
  std::string ToCsv() const;      // RFC 4180 quoting
  std::string ToJson() const;     // {"columns": [...], "rows": [{col: value}, ...]}
  std::string ToLatex() const;    // booktabs tabular, special characters escaped

  // Format from the extension: .md, .csv, .json, .tex. Atomic.
  Status Write(const std::filesystem::path& path) const;

 private:
  std::vector<std::string> columns_;
  std::vector<std::vector<TableCell>> rows_;
  int precision_ = 4;
};

// The table of ResultTable::ToJson back from its text (`source` names it in errors): the columns,
// then every row's cells (strings, integers, numbers; null for an empty cell), in column order.
Expected<ResultTable> ParseResultTableJson(const std::string& text, const std::string& source);
Expected<ResultTable> ReadResultTableJson(const std::filesystem::path& path);

}  // namespace semslam::io
