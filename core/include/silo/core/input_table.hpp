// Validated access to TOML input files (scenes, studies, shear tests, model parameters).
//
// Contract: every value is read through an InputTable, which remembers what was read. After a
// reader has taken what it knows, it calls RejectUnknownKeys(): any key nothing read is an error
// naming the file, line and key (pbrt-v4's ParameterDictionary::ReportUnused). A misspelt
// `cohesion_energy_densty` therefore never falls back silently to a default. Wrong types, and
// values that break a rule checked by the caller (Fail), give an InputError with file:line too.
// toml++ stays out of this header.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "silo/core/error.hpp"

namespace silo {

class InputTable {
 public:
  /// Parses a TOML file; syntax errors become InputError with the file and line.
  static InputTable ParseFile(const std::string& path);
  /// Parses TOML text; `source_name` stands in for the file name in messages.
  static InputTable ParseString(std::string_view text, std::string source_name);

  bool Has(std::string_view key) const;
  std::vector<std::string> Keys() const;
  /// Dotted path of this table inside the document ("" for the root, "hopper", "runs[2]").
  const std::string& path() const { return path_; }
  const std::string& file() const;

  // Scalars. Integers are accepted where a double is asked for; nan and inf are refused ("not
  // finite") wherever a number is read.
  double GetDouble(std::string_view key, double default_value) const;
  std::optional<double> OptionalDouble(std::string_view key) const;
  double RequireDouble(std::string_view key) const;
  std::int64_t GetInt(std::string_view key, std::int64_t default_value) const;
  std::optional<std::int64_t> OptionalInt(std::string_view key) const;
  /// An integer in [min, max], checked before any narrowing: the error names the range.
  std::int64_t GetInt(std::string_view key, std::int64_t default_value, std::int64_t min,
                      std::int64_t max) const;
  std::optional<std::int64_t> OptionalInt(std::string_view key, std::int64_t min,
                                          std::int64_t max) const;
  bool GetBool(std::string_view key, bool default_value) const;
  std::string GetString(std::string_view key, const std::string& default_value) const;
  std::optional<std::string> OptionalString(std::string_view key) const;
  std::string RequireString(std::string_view key) const;
  /// A string that must be one of `choices`; the error lists them.
  std::string GetChoice(std::string_view key, const std::vector<std::string>& choices,
                        const std::string& default_value) const;
  std::vector<double> GetDoubleArray(std::string_view key) const;       ///< empty if absent
  std::vector<std::string> GetStringArray(std::string_view key) const;  ///< empty if absent

  // Nested tables and arrays of tables.
  std::optional<InputTable> OptionalTable(std::string_view key) const;
  InputTable RequireTable(std::string_view key) const;
  std::vector<InputTable> TableArray(std::string_view key) const;  ///< empty if absent

  /// Location of `key` (its line), or of this table if key is empty or absent.
  InputLocation Where(std::string_view key = {}) const;
  /// Throws InputError at `key`'s line, quoting its value as written, with `rule`.
  [[noreturn]] void Fail(std::string_view key, const std::string& rule) const;
  /// Throws InputError for the first key, in this table or any table read from it, that no
  /// accessor above has read.
  void RejectUnknownKeys() const;

  struct Document;  // implementation detail (holds the toml++ tree)

 private:
  InputTable(std::shared_ptr<Document> doc, const void* table, std::string path);
  const void* Lookup(std::string_view key) const;  // marks the node as read
  std::string FullKey(std::string_view key) const;

  std::shared_ptr<Document> doc_;
  const void* table_ = nullptr;  // const toml::table*
  std::string path_;
};

}  // namespace silo
