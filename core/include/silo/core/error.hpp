// Typed exceptions of the toolkit. Libraries throw these; only `main` decides to exit.
//
// InputError carries where bad input came from (file, line, key, value) and the rule it broke, so
// that every message a user sees can name all of them. NumericalError is for a solver that failed
// or would have returned NaN: it says which routine failed and why, never a silent NaN.
#pragma once

#include <stdexcept>
#include <string>

namespace silo {

/// Base of every exception the toolkit throws.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Where a value came from: a file and line, or a command-line flag (file empty, line 0).
struct InputLocation {
  std::string file;              ///< path as the user gave it; empty for command-line flags
  int line = 0;                  ///< 1-based line, 0 if unknown
  std::string Describe() const;  ///< "scene.toml:12", "scene.toml", or "command line"
};

/// Bad input: names the location, the key, the offending value and the rule it broke.
class InputError : public Error {
 public:
  InputError(InputLocation where, std::string key, std::string value, std::string rule);
  const InputLocation& where() const { return where_; }
  const std::string& key() const { return key_; }
  const std::string& value() const { return value_; }
  const std::string& rule() const { return rule_; }

 private:
  InputLocation where_;
  std::string key_, value_, rule_;
};

/// A checkpoint or packing file whose container is sound (checksum, version) but whose content is
/// not: an index out of range, arrays of unequal length, a non-finite time. A file on disk is
/// input like any other, so its content is validated before any of it is used.
class CheckpointError : public Error {
 public:
  /// `source`: the file; `section`: the section (field) at fault; `rule`: "[3] = 7: must be < 2".
  CheckpointError(const std::string& source, std::string section, const std::string& rule);
  const std::string& section() const { return section_; }

 private:
  std::string section_;
};

/// A run stopped on request (SIGINT/SIGTERM) at a point with nothing to resume from (the fill).
class Interrupted : public Error {
 public:
  using Error::Error;
};

/// Cuts a value quoted in a message to `max_chars` characters (plus "..." and the length), so a
/// 2 MB line gives a short message.
std::string Abbreviate(const std::string& value, std::size_t max_chars = 80);

/// A numerical routine (ODE solver, root finder, fit) failed; the message names it and the cause.
class NumericalError : public Error {
 public:
  using Error::Error;
};

/// A parameter struct failed its IsValid() check; the message is IsValid's.
class InvalidParameters : public Error {
 public:
  using Error::Error;
};

/// Throws InvalidParameters with the message of `params.IsValid(&msg)` if it returns false.
template <class Params>
void RequireValid(const Params& params) {
  std::string message;
  if (!params.IsValid(&message)) throw InvalidParameters(message);
}

}  // namespace silo
