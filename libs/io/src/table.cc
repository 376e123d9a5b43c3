#include "semslam/io/table.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "semslam/core/file_util.h"

namespace semslam::io {
namespace fs = std::filesystem;

namespace {

bool IsNumber(const TableCell& c) { return std::holds_alternative<double>(c) || std::holds_alternative<int64_t>(c); }

std::string FormatFixed(double v, int decimals) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[512];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals < 0 ? 0 : (decimals > 17 ? 17 : decimals), v);
  return buf;
}

std::string CellText(const TableCell& c, int decimals) {
  if (std::holds_alternative<std::string>(c)) return std::get<std::string>(c);
  if (std::holds_alternative<double>(c)) return FormatFixed(std::get<double>(c), decimals);
  if (std::holds_alternative<int64_t>(c)) return std::to_string(std::get<int64_t>(c));
  return "";
}

std::string EscapeMarkdown(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|')
      out += "\\|";
    else if (c == '\n' || c == '\r')
      out += ' ';
    else
      out += c;
  }
  return out;
}

std::string QuoteCsv(const std::string& s) {
  const bool needs =
      s.find_first_of(",\"\r\n") != std::string::npos || (!s.empty() && (s.front() == ' ' || s.back() == ' '));
  if (!needs) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"')
      out += "\"\"";
    else
      out += c;
  }
  return out + "\"";
}

std::string EscapeLatex(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "\\&";
        break;
      case '%':
        out += "\\%";
        break;
      case '$':
        out += "\\$";
        break;
      case '#':
        out += "\\#";
        break;
      case '_':
        out += "\\_";
        break;
      case '{':
        out += "\\{";
        break;
      case '}':
        out += "\\}";
        break;
      case '~':
        out += "\\textasciitilde{}";
        break;
      case '^':
        out += "\\textasciicircum{}";
        break;
      case '\\':
        out += "\\textbackslash{}";
        break;
      case '\n':
      case '\r':
        out += ' ';
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace

ResultTable::ResultTable(std::vector<std::string> columns) : columns_(std::move(columns)) {}

Status ResultTable::AddRow(std::vector<TableCell> row) {
  if (row.size() != columns_.size())
    return InvalidArgument("table row has " + std::to_string(row.size()) + " cells, expected " +
                           std::to_string(columns_.size()) + " (one per column)");
  rows_.push_back(std::move(row));
  return Status::Ok();
}

std::string ResultTable::ToMarkdown() const {
  std::ostringstream o;
  if (!title.empty()) o << "**" << EscapeMarkdown(title) << "**\n\n";
  if (columns_.empty()) return o.str();
  // Right-align columns whose non-empty cells are all numbers.
  std::vector<bool> numeric(columns_.size(), true);
  for (const auto& r : rows_)
    for (size_t c = 0; c < r.size(); ++c)
      if (!std::holds_alternative<std::monostate>(r[c]) && !IsNumber(r[c])) numeric[c] = false;
  o << "|";
  for (const auto& c : columns_) o << " " << EscapeMarkdown(c) << " |";
  o << "\n|";
  for (size_t c = 0; c < columns_.size(); ++c) o << (numeric[c] && !rows_.empty() ? " ---: |" : " --- |");
  o << "\n";
  for (const auto& r : rows_) {
    o << "|";
    for (const auto& cell : r) o << " " << EscapeMarkdown(CellText(cell, precision_)) << " |";
    o << "\n";
  }
  return o.str();
}

std::string ResultTable::ToCsv() const {
  std::string out;
  for (size_t c = 0; c < columns_.size(); ++c) out += (c ? "," : "") + QuoteCsv(columns_[c]);
  out += "\r\n";
  for (const auto& r : rows_) {
    for (size_t c = 0; c < r.size(); ++c) out += (c ? "," : "") + QuoteCsv(CellText(r[c], precision_));
    out += "\r\n";
  }
  return out;
}

std::string ResultTable::ToJson() const {
  nlohmann::ordered_json j;
  if (!title.empty()) j["title"] = title;
  j["columns"] = columns_;
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const auto& r : rows_) {
    nlohmann::ordered_json obj = nlohmann::ordered_json::object();
    for (size_t c = 0; c < r.size(); ++c) {
      const TableCell& cell = r[c];
      if (std::holds_alternative<std::string>(cell))
        obj[columns_[c]] = std::get<std::string>(cell);
      else if (std::holds_alternative<int64_t>(cell))
        obj[columns_[c]] = std::get<int64_t>(cell);
      else if (std::holds_alternative<double>(cell) && std::isfinite(std::get<double>(cell)))
        obj[columns_[c]] = std::get<double>(cell);
      else
        obj[columns_[c]] = nullptr;  // empty cell, NaN or infinity
    }
    rows.push_back(std::move(obj));
  }
  j["rows"] = std::move(rows);
  return j.dump(2) + "\n";
}

std::string ResultTable::ToLatex() const {
  std::ostringstream o;
  std::vector<bool> numeric(columns_.size(), true);
  for (const auto& r : rows_)
    for (size_t c = 0; c < r.size(); ++c)
      if (!std::holds_alternative<std::monostate>(r[c]) && !IsNumber(r[c])) numeric[c] = false;
  if (!title.empty()) o << "\\begin{table}\n\\centering\n\\caption{" << EscapeLatex(title) << "}\n";
  o << "\\begin{tabular}{";
  for (size_t c = 0; c < columns_.size(); ++c) o << (numeric[c] && !rows_.empty() ? 'r' : 'l');
  o << "}\n\\toprule\n";
  for (size_t c = 0; c < columns_.size(); ++c) o << (c ? " & " : "") << EscapeLatex(columns_[c]);
  o << " \\\\\n\\midrule\n";
  for (const auto& r : rows_) {
    for (size_t c = 0; c < r.size(); ++c) {
      std::string t = CellText(r[c], precision_);
      if (std::holds_alternative<double>(r[c]) && !std::isfinite(std::get<double>(r[c]))) t = "--";
      o << (c ? " & " : "") << EscapeLatex(t);
    }
    o << " \\\\\n";
  }
  o << "\\bottomrule\n\\end{tabular}\n";
  if (!title.empty()) o << "\\end{table}\n";
  return o.str();
}

Status ResultTable::Write(const fs::path& path) const {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".md" || ext == ".markdown") return AtomicWriteString(path, ToMarkdown());
  if (ext == ".csv") return AtomicWriteString(path, ToCsv());
  if (ext == ".json") return AtomicWriteString(path, ToJson());
  if (ext == ".tex") return AtomicWriteString(path, ToLatex());
  return InvalidArgument("cannot write table " + path.string() + ": unknown extension '" + ext +
                         "' (expected .md, .csv, .json or .tex)");
}

namespace {

Expected<TableCell> TableCellFromJson(const nlohmann::json& v, const std::string& where) {
  if (v.is_null()) return TableCell(std::monostate{});
  if (v.is_string()) return TableCell(v.get<std::string>());
  if (v.is_number_integer() && !v.is_number_unsigned()) return TableCell(v.get<int64_t>());
  if (v.is_number_unsigned()) {
    const auto u = v.get<uint64_t>();
    if (u <= static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) return TableCell(static_cast<int64_t>(u));
    return TableCell(static_cast<double>(u));
  }
  if (v.is_number_float()) return TableCell(v.get<double>());
  return InvalidArgument(where + ": expected a string, a number or null, found " + std::string(v.type_name()));
}

}  // namespace

Expected<ResultTable> ParseResultTableJson(const std::string& text, const std::string& source) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return InvalidArgument(source + ": not valid JSON");
  if (!j.is_object() || !j.contains("columns") || !j["columns"].is_array() || !j.contains("rows") ||
      !j["rows"].is_array())
    return InvalidArgument(source + ": expected a result table {\"columns\": [...], \"rows\": [...]}");
  std::vector<std::string> columns;
  for (const auto& c : j["columns"]) {
    if (!c.is_string()) return InvalidArgument(source + ": every entry of \"columns\" must be a string");
    columns.push_back(c.get<std::string>());
  }
  ResultTable table(columns);
  if (j.contains("title") && j["title"].is_string()) table.title = j["title"].get<std::string>();
  size_t index = 0;
  for (const auto& r : j["rows"]) {
    const std::string where = source + ": rows[" + std::to_string(index++) + "]";
    if (!r.is_object()) return InvalidArgument(where + ": expected an object");
    std::vector<TableCell> row;
    for (const auto& c : columns) {
      if (!r.contains(c)) {
        row.emplace_back(std::monostate{});
        continue;
      }
      SEMSLAM_ASSIGN_OR_RETURN(TableCell cell, TableCellFromJson(r[c], where + "." + c));
      row.push_back(std::move(cell));
    }
    SEMSLAM_RETURN_IF_ERROR(table.AddRow(std::move(row)));
  }
  return table;
}

Expected<ResultTable> ReadResultTableJson(const fs::path& path) {
  // A result table is a few kB per row; the cap keeps a wrong file from taking ~10x its size in JSON nodes.
  constexpr uintmax_t kMaxTableBytes = uintmax_t{64} << 20;
  std::error_code ec;
  if (const uintmax_t size = fs::file_size(path, ec); !ec && size > kMaxTableBytes)
    return InvalidArgument(path.string() + ": " + std::to_string(size) + " bytes, more than a result table's limit of " +
                           std::to_string(kMaxTableBytes) + " bytes");
  SEMSLAM_ASSIGN_OR_RETURN(const std::string text, ReadFileToString(path));
  return ParseResultTableJson(text, path.string());
}

}  // namespace semslam::io
