// Reading silo's own JSON files (study.json and the files beside it) for a report, so that a
// damaged file is refused with its path and key, never with nlohmann's text or a crash (issue 38).
//
// Two layers: a shape check before any section reads the file (each key a section reads
// unconditionally, with its type; fixed-length arrays such as "bracket" with their length, since
// indexing a short one is undefined behaviour), and a guard around each section that turns any
// nlohmann exception left into an InputError naming the file and the section's key.
#pragma once

#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "silo/core/atomic_file.hpp"
#include "silo/core/error.hpp"

namespace silo::reports {

/// What a key must hold.
enum class JsonKind { kString, kNumber, kInteger, kBool, kObject, kArray, kPair };

/// One rule of a file's shape: `path` is keys separated by '/', '*' for every element of an array
/// ("cases/*/tomas_fit"); a required key must be present wherever its parent is.
struct JsonRule {
  std::string_view path;
  JsonKind kind;
  bool required = true;
};

namespace detail {

inline std::string ShownJson(const nlohmann::json& v) {
  std::string text = v.dump();
  return text.size() > 60 ? text.substr(0, 57) + "..." : text;
}

inline const char* KindWords(JsonKind kind) {
  switch (kind) {
    case JsonKind::kString:
      return "must be a string";
    case JsonKind::kNumber:
      return "must be a finite number";
    case JsonKind::kInteger:
      return "must be an integer";
    case JsonKind::kBool:
      return "must be true or false";
    case JsonKind::kObject:
      return "must be an object";
    case JsonKind::kArray:
      return "must be a list";
    case JsonKind::kPair:
      return "must be a pair of finite numbers [a, b]";
  }
  return "";
}

inline bool IsFiniteNumber(const nlohmann::json& v) {
  return v.is_number() && std::isfinite(v.get<double>());
}

inline bool HasKind(const nlohmann::json& v, JsonKind kind) {
  switch (kind) {
    case JsonKind::kString:
      return v.is_string();
    case JsonKind::kNumber:
      return IsFiniteNumber(v);
    case JsonKind::kInteger:
      return v.is_number_integer();
    case JsonKind::kBool:
      return v.is_boolean();
    case JsonKind::kObject:
      return v.is_object();
    case JsonKind::kArray:
      return v.is_array();
    case JsonKind::kPair:
      return v.is_array() && v.size() == 2 && IsFiniteNumber(v[0]) && IsFiniteNumber(v[1]);
  }
  return false;
}

// Walks `rest` of a rule from `node` (at key `key`), checking the leaf.
inline void CheckRule(const nlohmann::json& node, std::string_view rest, const std::string& key,
                      const JsonRule& rule, const std::string& file) {
  if (rest.empty()) {
    if (!HasKind(node, rule.kind))
      throw InputError({file, 0}, key, ShownJson(node), KindWords(rule.kind));
    return;
  }
  const std::size_t slash = rest.find('/');
  const std::string_view part = rest.substr(0, slash);
  const std::string_view tail = slash == std::string_view::npos ? "" : rest.substr(slash + 1);
  if (part == "*") {  // every element of a list (the list's own rule checks that it is one)
    if (!node.is_array()) return;
    for (std::size_t i = 0; i < node.size(); ++i)
      CheckRule(node[i], tail, key + "[" + std::to_string(i) + "]", rule, file);
    return;
  }
  if (!node.is_object()) return;  // the parent's rule says what it must be
  const std::string name(part);
  const std::string at = key.empty() ? name : key + "." + name;
  if (!node.contains(name)) {
    if (rule.required && tail.empty())
      throw InputError({file, 0}, at, "", "is missing: the report needs it");
    return;
  }
  CheckRule(node.at(name), tail, at, rule, file);
}

}  // namespace detail

/// Throws InputError (file, key as "cases[2].name", the value, the rule) for the first rule broken.
inline void RequireJsonShape(const nlohmann::json& root, const std::vector<JsonRule>& rules,
                             const std::string& file) {
  if (!root.is_object())
    throw InputError({file, 0}, "(top level)", detail::ShownJson(root), "must be a JSON object");
  for (const JsonRule& rule : rules) detail::CheckRule(root, rule.path, "", rule, file);
}

/// An nlohmann exception in words: which kind of fault, without the library's "[json.exception..]".
inline std::string JsonFaultInWords(const nlohmann::json::exception& e) {
  std::string text = e.what();
  if (const std::size_t close = text.find("] ");
      text.rfind("[json.exception", 0) == 0 && close != std::string::npos)
    text = text.substr(close + 2);
  if (dynamic_cast<const nlohmann::json::parse_error*>(&e) != nullptr)
    return "is not valid JSON (" + text + ")";
  if (dynamic_cast<const nlohmann::json::type_error*>(&e) != nullptr)
    return "holds a value of the wrong type (" + text + ")";
  if (dynamic_cast<const nlohmann::json::out_of_range*>(&e) != nullptr)
    return "lacks a key or element the report reads (" + text + ")";
  return "holds an unexpected value (" + text + ")";
}

/// The file parsed, or InputError naming it (a truncated or damaged file).
inline nlohmann::json ReadJsonFile(const std::string& file) {
  try {
    return nlohmann::json::parse(ReadFile(file));
  } catch (const nlohmann::json::exception& e) {
    throw InputError({file, 0}, "(whole file)", "", JsonFaultInWords(e));
  }
}

/// Runs `section`, which reads `key` of `file`: a JSON fault the shape check did not foresee is an
/// InputError naming both.
inline void ReadingJson(const std::string& file, const std::string& key,
                        const std::function<void()>& section) {
  try {
    section();
  } catch (const nlohmann::json::exception& e) {
    throw InputError({file, 0}, key, "", JsonFaultInWords(e));
  }
}

}  // namespace silo::reports
