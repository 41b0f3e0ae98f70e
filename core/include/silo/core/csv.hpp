// Plain CSV tables with a header row: the exchange format of time series, profiles and curves.
//
// CsvTable::Read accepts '#' comment lines, an optional unit row directly under the header
// (a row whose first cell is non-numeric, e.g. "s,m/s"), and rejects ragged rows and cells that
// are not numbers (NaN and Inf included) with the file, line and column named.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace silo {

struct CsvTable {
  std::vector<std::string> columns;       ///< header names
  std::vector<std::string> units;         ///< unit row if present, else empty
  std::vector<std::vector<double>> rows;  ///< rows[i][j] = row i, column j

  /// Index of a named column; throws silo::InputError listing the available columns.
  std::size_t Column(const std::string& name, const std::string& file = "") const;
  std::vector<double> ColumnValues(const std::string& name, const std::string& file = "") const;
  /// SI factor of a column's unit from the unit row: 1 without a unit row, the factor of the
  /// matching `allowed` unit, else silo::InputError (file, line 2, column, unit) listing them.
  double UnitFactor(std::size_t column, const std::string& file,
                    const std::vector<std::pair<std::string, double>>& allowed) const;

  static CsvTable Read(const std::string& path);
  static CsvTable Parse(const std::string& text, const std::string& source_name);
};

/// Builds CSV text row by row with full double precision, then writes it atomically.
class CsvWriter {
 public:
  explicit CsvWriter(std::vector<std::string> columns);
  void AddRow(const std::vector<double>& values);  ///< throws if the width does not match
  std::string Text() const;
  void Write(const std::string& path) const;  ///< atomic (see atomic_file.hpp)

 private:
  std::vector<std::string> columns_;
  std::string body_;
};

}  // namespace silo
