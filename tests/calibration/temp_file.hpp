// Test input files for the calibration suites: text written to the temporary folder.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

namespace silo::calibration::testing {

/// Writes `text` to <temp>/name and returns the path.
inline std::string Write(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path.string();
}

}  // namespace silo::calibration::testing
