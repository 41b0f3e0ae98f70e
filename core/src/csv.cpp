#include "silo/core/csv.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <sstream>

#include "silo/core/atomic_file.hpp"
#include "silo/core/error.hpp"

namespace silo {

namespace {

std::vector<std::string> SplitCells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream s(line);
  while (std::getline(s, cell, ',')) {
    const auto b = cell.find_first_not_of(" \t\r");
    const auto e = cell.find_last_not_of(" \t\r");
    cells.push_back(b == std::string::npos ? std::string() : cell.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

bool ParseNumber(const std::string& cell, double* out) {
  if (cell.empty()) return false;
  const char* first = cell.data();
  const char* last = cell.data() + cell.size();
  if (*first == '+') ++first;
  auto [ptr, ec] = std::from_chars(first, last, *out);
  return ec == std::errc() && ptr == last;
}

}  // namespace

std::size_t CsvTable::Column(const std::string& name, const std::string& file) const {
  for (std::size_t j = 0; j < columns.size(); ++j)
    if (columns[j] == name) return j;
  std::string list;
  for (const auto& c : columns) list += (list.empty() ? "" : ", ") + c;
  throw InputError(InputLocation{file, 1}, "", name, "no such column; the file has: " + list);
}

std::vector<double> CsvTable::ColumnValues(const std::string& name, const std::string& file) const {
  const std::size_t j = Column(name, file);
  std::vector<double> out;
  out.reserve(rows.size());
  for (const auto& r : rows) out.push_back(r[j]);
  return out;
}

double CsvTable::UnitFactor(std::size_t column, const std::string& file,
                            const std::vector<std::pair<std::string, double>>& allowed) const {
  if (units.empty()) return 1.0;
  for (const auto& [name, factor] : allowed)
    if (units.at(column) == name) return factor;
  std::string list;
  for (const auto& [name, factor] : allowed) list += (list.empty() ? "" : ", ") + name;
  throw InputError(InputLocation{file, 2}, columns.at(column), units.at(column),
                   "unsupported unit; use one of: " + list);
}

CsvTable CsvTable::Read(const std::string& path) { return Parse(ReadFile(path), path); }

CsvTable CsvTable::Parse(const std::string& text, const std::string& source_name) {
  CsvTable table;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  bool unit_row_possible = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    auto cells = SplitCells(line);
    if (table.columns.empty()) {
      table.columns = cells;
      unit_row_possible = true;
      continue;
    }
    if (cells.size() != table.columns.size()) {
      throw InputError(
          InputLocation{source_name, line_no}, "", line,
          fmt::format("row has {} cells, the header has {}", cells.size(), table.columns.size()));
    }
    double probe = 0;
    if (unit_row_possible && !ParseNumber(cells[0], &probe) && table.rows.empty()) {
      table.units = cells;
      unit_row_possible = false;
      continue;
    }
    unit_row_possible = false;
    std::vector<double> row(cells.size());
    for (std::size_t j = 0; j < cells.size(); ++j) {
      if (!ParseNumber(cells[j], &row[j]) || !std::isfinite(row[j])) {
        throw InputError(InputLocation{source_name, line_no}, table.columns[j], cells[j],
                         "must be a finite number");
      }
    }
    table.rows.push_back(std::move(row));
  }
  if (table.columns.empty())
    throw InputError(InputLocation{source_name, 0}, "", "", "CSV file has no header row");
  return table;
}

CsvWriter::CsvWriter(std::vector<std::string> columns) : columns_(std::move(columns)) {}

void CsvWriter::AddRow(const std::vector<double>& values) {
  if (values.size() != columns_.size())
    throw Error(
        fmt::format("CsvWriter: row of {} values for {} columns", values.size(), columns_.size()));
  for (std::size_t j = 0; j < values.size(); ++j) {
    body_ += fmt::format("{}{:.10g}", j == 0 ? "" : ",", values[j]);
  }
  body_ += '\n';
}

std::string CsvWriter::Text() const {
  std::string header;
  for (std::size_t j = 0; j < columns_.size(); ++j) header += (j ? "," : "") + columns_[j];
  return header + "\n" + body_;
}

void CsvWriter::Write(const std::string& path) const { WriteFileAtomically(path, Text()); }

}  // namespace silo
