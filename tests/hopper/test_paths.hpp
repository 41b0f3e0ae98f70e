// Paths shared by the hopper suites: the shipped scenes and a fresh run folder per test.
#pragma once

#include <filesystem>
#include <string>

namespace silo::hopper::testing {

inline const std::string kScenes = std::string(SILO_SOURCE_DIR) + "/studies/scenes/";

/// A fresh folder per test (no packing reused from an earlier test run):
/// <temp>/silo_hopper_test_<name>/run.
inline std::string OutDir(const std::string& name) {
  const auto root = std::filesystem::temp_directory_path() / ("silo_hopper_test_" + name);
  std::filesystem::remove_all(root);
  return (root / "run").string();
}

}  // namespace silo::hopper::testing
