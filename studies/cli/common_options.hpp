// What the subcommands share: the options several of them take (--threads, --out, --json,
// --quiet), registered once so that their names, checks and help read the same in every command,
// and one way to print a result as JSON. Text output stays with each command (it is the command's
// own summary); the JSON keys are interfaces users' scripts rely on.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

namespace silo::cli {

/// --threads T: OpenMP threads, 1 to 1024. `help` says what they run (e.g. "per DEM run").
CLI::Option* AddThreadsOption(CLI::App& cmd, int& threads,
                              const std::string& help = "OpenMP threads (default 1)");
/// --out DIR: the command's output folder; `help` says what goes there.
CLI::Option* AddOutOption(CLI::App& cmd, std::string& out, const std::string& help);
/// --json: print the results as one JSON object (the keys the command documents) instead of text.
CLI::Option* AddJsonFlag(CLI::App& cmd, bool& json,
                         const std::string& help = "print the results as a JSON object");
/// --quiet: no progress output.
CLI::Option* AddQuietFlag(CLI::App& cmd, bool& quiet);

/// Prints `j` on stdout, indented by 2, with a final newline (every command's --json output).
void PrintJson(const nlohmann::json& j);

/// Runs `run(*options)` when the subcommand is selected; the options live as long as the app.
template <class Options, class Run>
void SetRun(CLI::App& cmd, std::shared_ptr<Options> options, Run run) {
  cmd.callback([options, run] { run(*options); });
}

}  // namespace silo::cli
