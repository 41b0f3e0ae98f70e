#include "silo/core/error.hpp"

#include <utility>

namespace silo {

std::string InputLocation::Describe() const {
  if (file.empty()) return "command line";
  if (line <= 0) return file;
  return file + ":" + std::to_string(line);
}

std::string Abbreviate(const std::string& value, std::size_t max_chars) {
  if (value.size() <= max_chars) return value;
  return value.substr(0, max_chars) + "... (" + std::to_string(value.size()) + " characters)";
}

CheckpointError::CheckpointError(const std::string& source, std::string section,
                                 const std::string& rule)
    : Error("checkpoint '" + source + "': section '" + section + "'" + rule),
      section_(std::move(section)) {}

InputError::InputError(InputLocation where, std::string key, std::string value, std::string rule)
    : Error(where.Describe() + ": " +
            (key.empty() ? std::string() : "key '" + Abbreviate(key) + "'") +
            (value.empty() ? std::string() : (key.empty() ? "value " : " = ") + Abbreviate(value)) +
            (key.empty() && value.empty() ? std::string() : ": ") + rule),
      where_(std::move(where)),
      key_(std::move(key)),
      value_(std::move(value)),
      rule_(std::move(rule)) {}

}  // namespace silo
