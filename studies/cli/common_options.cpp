#include "common_options.hpp"

#include <iostream>

namespace silo::cli {

CLI::Option* AddThreadsOption(CLI::App& cmd, int& threads, const std::string& help) {
  return cmd.add_option("--threads", threads, help)->check(CLI::Range(1, 1024));
}

CLI::Option* AddOutOption(CLI::App& cmd, std::string& out, const std::string& help) {
  return cmd.add_option("--out", out, help);
}

CLI::Option* AddJsonFlag(CLI::App& cmd, bool& json, const std::string& help) {
  return cmd.add_flag("--json", json, help);
}

CLI::Option* AddQuietFlag(CLI::App& cmd, bool& quiet) {
  return cmd.add_flag("--quiet", quiet, "no progress output");
}

void PrintJson(const nlohmann::json& j) { std::cout << j.dump(2) << "\n"; }

}  // namespace silo::cli
