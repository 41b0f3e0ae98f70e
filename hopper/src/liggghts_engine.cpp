#include "silo/hopper/liggghts_engine.hpp"

#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "silo/core/atomic_file.hpp"
#include "silo/core/error.hpp"
#include "silo/hopper/liggghts_import.hpp"

namespace silo::hopper {

namespace {

namespace fs = std::filesystem;

// Single-quoted for bash.
std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string Tail(const std::string& path, int lines) {
  if (!fs::exists(path)) return "(no " + path + ")";
  const std::string text = ReadFile(path);
  std::size_t pos = text.size();
  for (int n = 0; n <= lines && pos > 0; ++n) pos = text.rfind('\n', pos - 1);
  return text.substr(pos == std::string::npos ? 0 : pos + 1);
}

}  // namespace

std::string FindOnPath(const std::string& program) {
  if (program.find('/') != std::string::npos)
    return ::access(program.c_str(), X_OK) == 0 ? program : "";
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const std::string candidate = (dir.empty() ? "." : dir) + "/" + program;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

void RequireLiggghts(int processes) {
  const char* env = std::getenv("LIGGGHTS");
  const std::string liggghts = env && *env ? env : "liggghts";
  if (FindOnPath(liggghts).empty())
    throw Error(fmt::format(
        "engine liggghts: '{}' not found on PATH: install the Debian package liggghts "
        "(apt-get install liggghts; scripts/setup does), or set $LIGGGHTS to the binary",
        liggghts));
  if (processes > 1 && FindOnPath("mpirun").empty())
    throw Error(fmt::format(
        "engine liggghts: mpirun not found on PATH (needed for --processes {}): install the "
        "Debian package openmpi-bin (apt-get install openmpi-bin; scripts/setup does)",
        processes));
}

RunSummary RunLiggghtsEngine(const HopperScene& scene, const LiggghtsRunOptions& options) {
  if (options.processes < 1)
    throw InvalidParameters(fmt::format("processes = {}: must be >= 1", options.processes));
  RequireLiggghts(options.processes);
  const std::string deck_dir =
      options.deck_dir.empty() ? options.out_dir + "/liggghts" : options.deck_dir;
  LiggghtsExportOptions deck_options = options.deck;
  deck_options.processes = options.processes;
  const LiggghtsDeck deck = ExportLiggghtsDeck(scene, deck_options);
  WriteLiggghtsDeck(deck, deck_dir);
  if (!options.quiet)
    std::fprintf(stderr, "liggghts: %zu particles, dt = %.4g s, deck in %s, %d process(es)\n",
                 deck.particles, deck.time_step, deck_dir.c_str(), options.processes);
  std::string command = "";
  if (!options.mpirun_flags.empty()) command += "MPIRUN_FLAGS=" + Quote(options.mpirun_flags) + " ";
  command += "bash " + Quote(deck_dir + "/run.sh") + " " + std::to_string(options.processes);
  const int status = std::system(command.c_str());
  if (status == -1)
    throw Error("engine liggghts: could not start bash for " + deck_dir + "/run.sh");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw Error(fmt::format(
        "engine liggghts: {}/run.sh {} failed (status {}); last lines of {}/screen.txt:\n{}",
        deck_dir, options.processes, WIFEXITED(status) ? WEXITSTATUS(status) : -1, deck_dir,
        Tail(deck_dir + "/screen.txt", 15)));
  return ImportLiggghtsRun(deck_dir, options.out_dir);
}

}  // namespace silo::hopper
