#include "silo/core/input_table.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <set>
#include <sstream>

#include "silo/core/atomic_file.hpp"

namespace silo {

struct InputTable::Document {
  std::string file;
  std::vector<std::string> lines;  // source text, to quote values exactly as written
  toml::table root;
  std::set<const toml::node*> read;
};

namespace {

const toml::table& AsTable(const void* p) { return *static_cast<const toml::table*>(p); }

int LineOf(const toml::node& node) { return static_cast<int>(node.source().begin.line); }

std::vector<std::string> SplitLines(std::string_view text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = text.find('\n', start);
    lines.emplace_back(
        text.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start));
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return lines;
}

// The value as the user wrote it where it fits on one line, else as toml++ prints it.
std::string Quote(const toml::node& node, const std::vector<std::string>& lines) {
  const auto& src = node.source();
  if (src.begin.line == src.end.line && src.begin.line >= 1 && src.begin.line <= lines.size() &&
      !node.is_table() && !node.is_array_of_tables()) {
    const std::string& line = lines[src.begin.line - 1];
    const std::size_t b = src.begin.column - 1, e = src.end.column - 1;
    if (b < e && e <= line.size()) return line.substr(b, e - b);
  }
  if (node.is_table()) return "{table}";
  if (node.is_array_of_tables()) return "[[tables]]";
  std::ostringstream s;
  node.visit([&s](const auto& n) { s << n; });
  return s.str();
}

// A number node as a double. An integer is a number only while a double holds it exactly
// (|i| <= 2^53): toml++ returns no value for a larger one, and a rounded one would not be what the
// user wrote. nullopt for anything else.
std::optional<double> NumberOf(const toml::node& node) {
  if (node.is_floating_point()) return node.value<double>();
  if (!node.is_integer()) return std::nullopt;
  constexpr std::int64_t kExact = std::int64_t{1} << 53;
  const std::int64_t i = *node.value<std::int64_t>();
  if (i > kExact || i < -kExact) return std::nullopt;
  return static_cast<double>(i);
}

bool IsHugeInteger(const toml::node& node) { return node.is_integer() && !NumberOf(node); }

constexpr const char* kHugeIntegerRule =
    "an integer beyond 2^53 = 9007199254740992 is not a number a double holds exactly: "
    "write a floating-point value";

}  // namespace

InputTable::InputTable(std::shared_ptr<Document> doc, const void* table, std::string path)
    : doc_(std::move(doc)), table_(table), path_(std::move(path)) {}

InputTable InputTable::ParseFile(const std::string& path) {
  auto doc = std::make_shared<Document>();
  doc->file = path;
  std::string text;
  try {
    text = ReadFile(path);
  } catch (const Error& e) {
    throw InputError(InputLocation{path, 0}, "", "", e.what());
  }
  doc->lines = SplitLines(text);
  try {
    doc->root = toml::parse(text, std::string_view(doc->file));
  } catch (const toml::parse_error& e) {
    InputLocation where{path, static_cast<int>(e.source().begin.line)};
    throw InputError(where, "", "",
                     std::string("TOML syntax error: ") + std::string(e.description()));
  }
  const void* root = &doc->root;
  return InputTable(std::move(doc), root, "");
}

InputTable InputTable::ParseString(std::string_view text, std::string source_name) {
  auto doc = std::make_shared<Document>();
  doc->file = std::move(source_name);
  doc->lines = SplitLines(text);
  try {
    doc->root = toml::parse(text, std::string_view(doc->file));
  } catch (const toml::parse_error& e) {
    InputLocation where{doc->file, static_cast<int>(e.source().begin.line)};
    throw InputError(where, "", "",
                     std::string("TOML syntax error: ") + std::string(e.description()));
  }
  const void* root = &doc->root;
  return InputTable(std::move(doc), root, "");
}

const std::string& InputTable::file() const { return doc_->file; }

std::string InputTable::FullKey(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

bool InputTable::Has(std::string_view key) const { return AsTable(table_).contains(key); }

std::vector<std::string> InputTable::Keys() const {
  std::vector<std::string> keys;
  for (const auto& [k, v] : AsTable(table_)) keys.emplace_back(k.str());
  return keys;
}

const void* InputTable::Lookup(std::string_view key) const {
  const toml::node* node = AsTable(table_).get(key);
  if (node != nullptr) doc_->read.insert(node);
  return node;
}

InputLocation InputTable::Where(std::string_view key) const {
  const toml::node* node = key.empty() ? nullptr : AsTable(table_).get(key);
  const toml::node& at = node != nullptr ? *node : AsTable(table_);
  return InputLocation{doc_->file, LineOf(at)};
}

void InputTable::Fail(std::string_view key, const std::string& rule) const {
  const toml::node* node = AsTable(table_).get(key);
  throw InputError(Where(key), FullKey(key), node != nullptr ? Quote(*node, doc_->lines) : "",
                   rule);
}

std::optional<double> InputTable::OptionalDouble(std::string_view key) const {
  const auto* node = static_cast<const toml::node*>(Lookup(key));
  if (node == nullptr) return std::nullopt;
  if (IsHugeInteger(*node)) Fail(key, kHugeIntegerRule);
  if (const auto v = NumberOf(*node)) {
    if (!std::isfinite(*v)) Fail(key, "not finite: must be a finite number");
    return *v;
  }
  Fail(key, "must be a number");
}

double InputTable::GetDouble(std::string_view key, double default_value) const {
  return OptionalDouble(key).value_or(default_value);
}

double InputTable::RequireDouble(std::string_view key) const {
  auto v = OptionalDouble(key);
  if (!v) throw InputError(Where(), FullKey(key), "", "required number is missing");
  return *v;
}

std::optional<std::int64_t> InputTable::OptionalInt(std::string_view key) const {
  const auto* node = static_cast<const toml::node*>(Lookup(key));
  if (node == nullptr) return std::nullopt;
  if (node->is_integer()) return *node->value<std::int64_t>();
  Fail(key, "must be an integer");
}

std::int64_t InputTable::GetInt(std::string_view key, std::int64_t default_value) const {
  return OptionalInt(key).value_or(default_value);
}

std::optional<std::int64_t> InputTable::OptionalInt(std::string_view key, std::int64_t min,
                                                    std::int64_t max) const {
  const auto v = OptionalInt(key);
  if (v && (*v < min || *v > max))
    Fail(key, "must be an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  return v;
}

std::int64_t InputTable::GetInt(std::string_view key, std::int64_t default_value, std::int64_t min,
                                std::int64_t max) const {
  return OptionalInt(key, min, max).value_or(default_value);
}

bool InputTable::GetBool(std::string_view key, bool default_value) const {
  const auto* node = static_cast<const toml::node*>(Lookup(key));
  if (node == nullptr) return default_value;
  if (node->is_boolean()) return *node->value<bool>();
  Fail(key, "must be true or false");
}

std::optional<std::string> InputTable::OptionalString(std::string_view key) const {
  const auto* node = static_cast<const toml::node*>(Lookup(key));
  if (node == nullptr) return std::nullopt;
  if (node->is_string()) return *node->value<std::string>();
  Fail(key, "must be a string");
}

std::string InputTable::GetString(std::string_view key, const std::string& default_value) const {
  return OptionalString(key).value_or(default_value);
}

std::string InputTable::RequireString(std::string_view key) const {
  auto v = OptionalString(key);
  if (!v) throw InputError(Where(), FullKey(key), "", "required string is missing");
  return *v;
}

std::string InputTable::GetChoice(std::string_view key, const std::vector<std::string>& choices,
                                  const std::string& default_value) const {
  auto v = OptionalString(key);
  if (!v) return default_value;
  for (const auto& c : choices)
    if (c == *v) return *v;
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
  Fail(key, "must be one of: " + list);
}

std::vector<double> InputTable::GetDoubleArray(std::string_view key) const {
  const auto* node = static_cast<const toml::node*>(Lookup(key));
  std::vector<double> out;
  if (node == nullptr) return out;
  const toml::array* arr = node->as_array();
  if (arr == nullptr) Fail(key, "must be an array of numbers");
  for (const auto& el : *arr) {
    if (IsHugeInteger(el))
      Fail(key, std::string("element ") + std::to_string(out.size()) + ": " + kHugeIntegerRule);
    const std::optional<double> v = NumberOf(el);
    if (!v) Fail(key, "must be an array of numbers");
    if (!std::isfinite(*v)) Fail(key, "not finite: every element must be a finite number");
    out.push_back(*v);
  }
  return out;
}

std::vector<std::string> InputTable::GetStringArray(std::string_view key) const {
  const auto* node = static_cast<const toml::node*>(Lookup(key));
  std::vector<std::string> out;
  if (node == nullptr) return out;
  const toml::array* arr = node->as_array();
  if (arr == nullptr) Fail(key, "must be an array of strings");
  for (const auto& el : *arr) {
    if (!el.is_string()) Fail(key, "must be an array of strings");
    out.push_back(*el.value<std::string>());
  }
  return out;
}

std::optional<InputTable> InputTable::OptionalTable(std::string_view key) const {
  const auto* node = static_cast<const toml::node*>(Lookup(key));
  if (node == nullptr) return std::nullopt;
  if (!node->is_table()) Fail(key, "must be a table");
  return InputTable(doc_, node->as_table(), FullKey(key));
}

InputTable InputTable::RequireTable(std::string_view key) const {
  auto t = OptionalTable(key);
  if (!t) throw InputError(Where(), FullKey(key), "", "required table is missing");
  return *t;
}

std::vector<InputTable> InputTable::TableArray(std::string_view key) const {
  const auto* node = static_cast<const toml::node*>(Lookup(key));
  std::vector<InputTable> out;
  if (node == nullptr) return out;
  if (!node->is_array_of_tables())
    Fail(key, "must be an array of tables ([[" + FullKey(key) + "]])");
  const toml::array& arr = *node->as_array();
  for (std::size_t i = 0; i < arr.size(); ++i) {
    doc_->read.insert(&arr[i]);
    out.push_back(
        InputTable(doc_, arr[i].as_table(), FullKey(key) + "[" + std::to_string(i) + "]"));
  }
  return out;
}

void InputTable::RejectUnknownKeys() const {
  for (const auto& [k, node] : AsTable(table_)) {
    std::string key(k.str());
    if (!doc_->read.count(&node)) {
      throw InputError(InputLocation{doc_->file, LineOf(node)}, FullKey(key),
                       Quote(node, doc_->lines),
                       "unknown key (misspelt, or not valid in this section)");
    }
    if (node.is_table()) {
      InputTable(doc_, node.as_table(), FullKey(key)).RejectUnknownKeys();
    } else if (node.is_array_of_tables()) {
      const toml::array& arr = *node.as_array();
      for (std::size_t i = 0; i < arr.size(); ++i)
        InputTable(doc_, arr[i].as_table(), FullKey(key) + "[" + std::to_string(i) + "]")
            .RejectUnknownKeys();
    }
  }
}

}  // namespace silo
