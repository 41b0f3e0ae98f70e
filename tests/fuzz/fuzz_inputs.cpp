// Deterministic mutation fuzzing of the `silo` program over the shipped inputs (issue 16).
//
//   fuzz_inputs SILO SOURCE_DIR WORK_DIR N [SEED]
//
// For each command (tomas, jenike with a shear-test file, jenike with a flow-function CSV,
// calibrate tomas, dem run --check on the small scenes, dem run --resume from a checkpoint with
// corrupted content and a valid checksum) it writes N mutated inputs (seeded: the same N and
// SEED give the same inputs), runs silo on each in a child process with a time limit, and
// counts the outcome classes:
//   rejected     exit 1 or 2 with a "silo: ..." message naming file:line (or a checkpoint section)
//   rejected_no_location  a clean refusal whose message names no place (reported, not a failure)
//   accepted     exit 0, no NaN or inf in stdout or any file written
//   nan_output   exit 0 but "nan"/"inf" in an output          -> failure
//   crash        killed by a signal or exit >= 128             -> failure
//   hang         still running after the time limit (killed)   -> failure
// Exit status 1 if any failure class is non-zero. Prints one line per command and class.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "silo/core/checkpoint_file.hpp"

namespace fs = std::filesystem;

namespace {

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
void Write(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

struct Outcome {
  int status = 0;  // exit code, or 128 + signal, or -1 for a hang
  std::string output;
};

// Runs argv with stdout+stderr to a file, killed after `limit_s`.
Outcome Run(const std::vector<std::string>& argv, const fs::path& log, double limit_s) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  Outcome o;
  const auto start = std::chrono::steady_clock::now();
  int st = 0;
  while (true) {
    const pid_t r = waitpid(pid, &st, WNOHANG);
    if (r == pid) break;
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > limit_s) {
      kill(pid, SIGKILL);
      waitpid(pid, &st, 0);
      o.status = -1;
      o.output = Read(log);
      return o;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  o.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  o.output = Read(log);
  return o;
}

// Text mutations: a number replaced by a hostile one, a line deleted or doubled, a byte changed,
// the file cut, a value made 100 kB long.
std::string Mutate(const std::string& text, std::mt19937_64& rng) {
  static const char* const kNumbers[] = {"0",     "-1",    "1e308", "-1e308",     "1e-308",
                                         "nan",   "inf",   "-inf",  "4294967297", "2147483648",
                                         "1e20",  "1e-20", "-0",    "1e300 GPa",  "\"1e300 GPa\"",
                                         "\"x\"", "true",  "[]",    "3.5",        "1e19"};
  std::string s = text;
  const int op = int(rng() % 8);
  if (op <= 2) {  // replace a number
    static const std::regex number(R"([-+]?[0-9]+(\.[0-9]*)?([eE][-+]?[0-9]+)?)");
    std::vector<std::pair<std::size_t, std::size_t>> spans;
    for (auto it = std::sregex_iterator(s.begin(), s.end(), number); it != std::sregex_iterator();
         ++it)
      spans.emplace_back(it->position(), it->length());
    if (!spans.empty()) {
      const auto [at, len] = spans[rng() % spans.size()];
      s.replace(at, len, kNumbers[rng() % std::size(kNumbers)]);
    }
    return s;
  }
  std::vector<std::string> lines;
  std::stringstream in(s);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  if (lines.empty()) return s;
  const std::size_t k = rng() % lines.size();
  switch (op) {
    case 3:
      lines.erase(lines.begin() + std::ptrdiff_t(k));
      break;
    case 4:
      lines.insert(lines.begin() + std::ptrdiff_t(k), lines[k]);
      break;
    case 5:
      if (!lines[k].empty()) lines[k][rng() % lines[k].size()] = char(32 + rng() % 95);
      break;
    case 6:
      lines.resize(k + 1);
      break;
    default:
      if (auto eq = lines[k].find('='); eq != std::string::npos)
        lines[k] = lines[k].substr(0, eq + 1) + " \"" + std::string(100000, 'x') + "\"";
      break;
  }
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

// A checkpoint with one section's content changed and a valid checksum.
std::string MutateCheckpoint(const silo::CheckpointFile& good, std::mt19937_64& rng) {
  static const char* const kDoubles[] = {
      "dem.particles.arrays", "dem.scalars", "dem.build_positions",
      "run.scalars",          "run.ts",      "run.v_out",
      "run.profile_sum",      "run.no_flow", "packing.scalars"};
  static const char* const kU32[] = {
      "dem.particles.id",  "dem.particles.material", "dem.pairs.offset", "dem.pairs.partner",
      "dem.walls.partner", "dem.wall_flags",         "run.crossed"};
  static const double kValues[] = {0,        -1,           1e308, -1e308, 1e-308, NAN,
                                   INFINITY, 4294967297.0, 1e20,  7,      0.5};
  silo::CheckpointFile f = good;
  if (rng() % 2) {
    const std::string name = kDoubles[rng() % std::size(kDoubles)];
    if (!f.Has(name)) return f.Serialize();
    auto v = f.Doubles(name);
    if (rng() % 5 == 0 && !v.empty())
      v.pop_back();
    else if (!v.empty())
      v[rng() % v.size()] = kValues[rng() % std::size(kValues)];
    f.PutDoubles(name, v);
  } else {
    const std::string name = kU32[rng() % std::size(kU32)];
    auto v = f.U32(name);
    if (rng() % 5 == 0 && !v.empty())
      v.pop_back();
    else if (!v.empty())
      v[rng() % v.size()] = std::uint32_t(rng() >> (rng() % 40));
    f.PutU32(name, v);
  }
  return f.Serialize();
}

bool HasNonFinite(const std::string& text) {
  static const std::regex bad(R"((^|[^A-Za-z_])(-?nan|-?inf|NaN|-?Inf|infinity)([^A-Za-z_]|$))");
  return std::regex_search(text, bad);
}

bool NonFiniteInFiles(const fs::path& dir) {
  if (!fs::exists(dir)) return false;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const auto ext = e.path().extension();
    if (e.is_regular_file() && (ext == ".csv" || ext == ".json") && HasNonFinite(Read(e.path())))
      return true;
  }
  return false;
}

struct Command {
  std::string name;
  std::vector<fs::path> inputs;  // mutated in turn
  std::string extension;
  // argv for the mutated file at `input`, outputs under `out`
  std::function<std::vector<std::string>(const fs::path& input, const fs::path& out)> argv;
  double limit_s = 20;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: fuzz_inputs SILO SOURCE_DIR WORK_DIR N [SEED]\n");
    return 2;
  }
  const std::string silo = fs::absolute(argv[1]).string();
  const fs::path src = argv[2], work = fs::absolute(argv[3]);
  const int n = std::atoi(argv[4]);
  const std::uint64_t seed = argc > 5 ? std::stoull(argv[5]) : 16;
  fs::remove_all(work);
  fs::create_directories(work);
  const fs::path scenes = src / "studies/scenes", examples = src / "studies/examples";

  // A tiny run whose checkpoint the resume command starts from (about a second).
  const fs::path tiny = work / "tiny.toml";
  {
    std::string scene = Read(scenes / "small_free_flowing.toml");
    scene = std::regex_replace(scene, std::regex("count = 1500"), "count = 40");
    scene =
        std::regex_replace(scene, std::regex("max_settle_time = 0.3"), "max_settle_time = 0.02");
    scene = std::regex_replace(scene, std::regex("max_time = 0.6"), "max_time = 0.02");
    scene = std::regex_replace(scene, std::regex("checkpoint_interval = 0"),
                               "checkpoint_interval = 0.005");
    scene =
        std::regex_replace(scene, std::regex("snapshot_interval = 0.1"), "snapshot_interval = 0");
    scene =
        std::regex_replace(scene, std::regex("field_times = \\[0.05\\]"), "field_times = [0.01]");
    Write(tiny, scene);
    const Outcome o =
        Run({silo, "dem", "run", tiny.string(), "--out", (work / "tiny/run").string(), "--quiet"},
            work / "tiny.log", 120);
    if (o.status != 0) {
      std::fprintf(stderr, "fuzz: the tiny run failed:\n%s\n", o.output.c_str());
      return 1;
    }
  }
  const silo::CheckpointFile checkpoint =
      silo::CheckpointFile::Read((work / "tiny/run/checkpoint.bin").string());

  std::vector<Command> commands = {
      {"tomas",
       {examples / "tomas/paper_hopper.toml"},
       ".toml",
       [&](const fs::path& in, const fs::path& out) {
         return std::vector<std::string>{silo,     "tomas", in.string(),
                                         "--json", "--csv", (out / "tomas.csv").string()};
       }},
      {"jenike",
       {examples / "jenike/limestone.toml"},
       ".toml",
       [&](const fs::path& in, const fs::path& out) {
         return std::vector<std::string>{silo,    "jenike",       in.string(), "--shape",
                                         "cone",  "--half-angle", "20",        "--json",
                                         "--out", out.string()};
       }},
      {"jenike_csv",
       {examples / "jenike/limestone.csv", examples / "jenike/flow_function.csv"},
       ".csv",
       [&](const fs::path& in, const fs::path& out) {
         if (in.string().find("flow_function") != std::string::npos)
           return std::vector<std::string>{
               silo,      "jenike", "--flow-function", in.string(), "--phi-e",      "30",
               "--phi-x", "19",     "--bulk-density",  "1300",      "--half-angle", "27.5",
               "--json",  "--out",  out.string()};
         return std::vector<std::string>{silo,    "jenike",       in.string(), "--shape",
                                         "cone",  "--half-angle", "20",        "--json",
                                         "--out", out.string()};
       }},
      {"calibrate_tomas",
       {src / "tests/data/calibration/synthetic_t76_0.06_bmin_0.002.csv"},
       ".csv",
       [&](const fs::path& in, const fs::path& out) {
         return std::vector<std::string>{silo,
                                         "calibrate",
                                         "tomas",
                                         in.string(),
                                         "--json",
                                         "--csv",
                                         (out / "fit.csv").string()};
       }},
      {"dem_run_check",
       {scenes / "small_free_flowing.toml", scenes / "small_cohesive.toml",
        scenes / "small_slot.toml", scenes / "paper_small.toml"},
       ".toml",
       [&](const fs::path& in, const fs::path& out) {
         return std::vector<std::string>{silo,      "dem",   "run",       in.string(),
                                         "--check", "--out", out.string()};
       }},
      {"dem_resume",
       {work / "tiny/run/checkpoint.bin"},
       ".bin",
       [&](const fs::path& in, const fs::path& out) {
         fs::create_directories(out / "run");
         fs::copy_file(in, out / "run/checkpoint.bin", fs::copy_options::overwrite_existing);
         return std::vector<std::string>{silo,          "dem",    "run",
                                         tiny.string(), "--out",  (out / "run").string(),
                                         "--resume",    "--quiet"};
       }},
  };

  static const std::regex located(
      R"(\.(toml|csv|bin|packing)(:[0-9]+)?: |section '|checkpoint '|--[a-z-]+')");
  bool failed = false;
  std::mt19937_64 rng(seed);
  for (auto& c : commands) {
    std::map<std::string, int> count;
    std::string example_failure;
    for (int i = 0; i < n; ++i) {
      const fs::path base = c.inputs[std::size_t(i) % c.inputs.size()];
      const fs::path dir = work / c.name / std::to_string(i);
      fs::create_directories(dir);
      const fs::path input = dir / ("input" + c.extension);
      if (c.name == "dem_resume")
        Write(input, MutateCheckpoint(checkpoint, rng));
      else
        Write(input, Mutate(Read(base), rng));
      // Shear-test CSVs and scene files name no other files; a TOML shear test may name its CSV.
      const fs::path out = dir / "out";
      const Outcome o = Run(c.argv(input, out), dir / "log.txt", c.limit_s);
      std::string cls;
      if (o.status == -1)
        cls = "hang";
      else if (o.status >= 128)
        cls = "crash";
      else if (o.status == 0)
        cls = (HasNonFinite(o.output) || NonFiniteInFiles(out) || NonFiniteInFiles(dir / "out/run"))
                  ? "nan_output"
                  : "accepted";
      else if (o.output.find("silo: ") != std::string::npos ||
               o.output.find("Error: ") != std::string::npos ||
               o.output.find("--help") != std::string::npos)
        cls = std::regex_search(o.output, located) ? "rejected" : "rejected_no_location";
      else
        cls = "crash";  // died without a message
      ++count[cls];
      const bool bad = cls == "hang" || cls == "crash" || cls == "nan_output";
      if (bad) {
        failed = true;
        if (example_failure.empty())
          example_failure = dir.string() + ": " + cls + ": " + o.output.substr(0, 300);
      } else if (cls != "rejected_no_location") {
        fs::remove_all(dir);  // keep only what needs a look
      }
    }
    for (const char* cls :
         {"rejected", "rejected_no_location", "accepted", "nan_output", "crash", "hang"})
      std::printf("fuzz %-16s %-22s %d\n", c.name.c_str(), cls, count[cls]);
    if (!example_failure.empty()) std::printf("  first failure: %s\n", example_failure.c_str());
  }
  return failed ? 1 : 0;
}
