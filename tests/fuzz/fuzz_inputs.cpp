// Deterministic mutation fuzzing of the `silo` program over the shipped inputs (issue 16).
//
//   fuzz_inputs SILO SOURCE_DIR WORK_DIR N [SEED [MIN_PER_COMMAND]]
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
//   long_run     still running after the limit, for a command whose accepted inputs run the DEM
//                (shear-test, study, calibrate cohesion): reported, not a failure
//   wrote_elsewhere  a report of a moved study folder wrote into the original -> failure
// Issue 38 added the commands shear_test, study, calibrate_cohesion, import_liggghts,
// export_liggghts and report, each over a share of N (the DEM-running ones a small one, so that
// CI stays short), with the mutation kinds that found its faults: integers beyond 2^53 in arrays,
// 1e300 and 1e-300 in times and rates, duplicated list entries, absurd atom counts and repeated
// atom ids in dumps, damaged JSON (values of the wrong type, emptied or shortened arrays, removed
// keys, a cut file) in a study folder that is moved before each report.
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
#include <memory>
#include <nlohmann/json.hpp>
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

// Issue 38's kinds for TOML and text inputs: a number replaced by a huge integer (beyond 2^53),
// 1e300 or 1e-300; an entry of a list repeated; else one of Mutate's.
std::string MutateHostile(const std::string& text, std::mt19937_64& rng) {
  static const char* const kHostile[] = {"9007199254740993",
                                         "-9007199254740993",
                                         "1000000000000000",
                                         "1e300",
                                         "1e-300",
                                         "-1e300",
                                         "1e15",
                                         "0"};
  const int op = int(rng() % 4);
  if (op == 0) {
    static const std::regex number(R"([-+]?[0-9]+(\.[0-9]*)?([eE][-+]?[0-9]+)?)");
    std::vector<std::pair<std::size_t, std::size_t>> spans;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), number);
         it != std::sregex_iterator(); ++it)
      spans.emplace_back(it->position(), it->length());
    if (spans.empty()) return text;
    std::string s = text;
    const auto [at, len] = spans[rng() % spans.size()];
    s.replace(at, len, kHostile[rng() % std::size(kHostile)]);
    return s;
  }
  if (op == 1) {  // [a, b] -> [a, a, b]: the first entry of a random one-line list, twice
    static const std::regex list(R"(\[\s*("[^"]*"|[^,\]\s]+))");
    std::vector<std::pair<std::size_t, std::string>> firsts;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), list);
         it != std::sregex_iterator(); ++it)
      firsts.emplace_back(it->position(1) + it->length(1), it->str(1));
    if (firsts.empty()) return Mutate(text, rng);
    const auto& [end, entry] = firsts[rng() % firsts.size()];
    return text.substr(0, end) + ", " + entry + text.substr(end);
  }
  return Mutate(text, rng);
}

// A LIGGGHTS dump: an absurd NUMBER OF ATOMS, an atom line given another's id, a mass of 1e308,
// else one of MutateHostile's.
std::string MutateDump(const std::string& text, std::mt19937_64& rng) {
  std::vector<std::string> lines;
  std::stringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  const int op = int(rng() % 5);
  if (lines.size() > 11 && op < 3) {
    const std::size_t k = 9 + rng() % (lines.size() - 9);
    if (op == 0) {
      lines[3] = rng() % 2 ? "1000000000000000" : "18446744073709551615";
    } else if (op == 1) {  // the id of atom line k, given to line k + 1 (or k - 1)
      const std::size_t other = k + 1 < lines.size() ? k + 1 : k - 1;
      lines[other] =
          lines[k].substr(0, lines[k].find(' ')) + lines[other].substr(lines[other].find(' '));
    } else {  // the last column (mass)
      std::string l = lines[k];
      while (!l.empty() && l.back() == ' ') l.pop_back();
      lines[k] = l.substr(0, l.rfind(' ') + 1) + "1e308";
    }
    std::string out;
    for (const auto& l : lines) out += l + "\n";
    return out;
  }
  return MutateHostile(text, rng);
}

// Every value of a JSON document, as a pointer, so that one can be damaged.
void Pointers(const nlohmann::json& j, const nlohmann::json::json_pointer& at,
              std::vector<nlohmann::json::json_pointer>& out) {
  out.push_back(at);
  if (j.is_object())
    for (auto it = j.begin(); it != j.end(); ++it) Pointers(it.value(), at / it.key(), out);
  else if (j.is_array())
    for (std::size_t i = 0; i < j.size(); ++i) Pointers(j[i], at / i, out);
}

// A study.json damaged as a disk, an editor or another program would: one value replaced by one
// of another type or a hostile number, an array emptied or cut to one entry, a key removed, or
// the file cut short.
std::string MutateJson(const std::string& text, std::mt19937_64& rng) {
  nlohmann::json j = nlohmann::json::parse(text);
  std::vector<nlohmann::json::json_pointer> all;
  Pointers(j, nlohmann::json::json_pointer(), all);
  const nlohmann::json::json_pointer at = all[1 + rng() % (all.size() - 1)];
  nlohmann::json& v = j[at];
  static const nlohmann::json kValues[] = {nullptr,
                                           "x",
                                           -1,
                                           0,
                                           1e300,
                                           9007199254740993ULL,
                                           nlohmann::json::array(),
                                           nlohmann::json::object(),
                                           true,
                                           1e-300};
  switch (rng() % 6) {
    case 0:
    case 1:
      v = kValues[rng() % std::size(kValues)];
      break;
    case 2:
      if (v.is_array())
        v = v.size() > 1 && rng() % 2 ? nlohmann::json::array({v[0]}) : nlohmann::json::array();
      else
        v = nullptr;
      break;
    case 3:
      j[at.parent_pointer()].is_object() ? void(j[at.parent_pointer()].erase(at.back()))
                                         : void(v = nullptr);
      break;
    case 4:
      if (v.is_array() && !v.empty())
        v.push_back(v[0]);  // a repeated entry
      else
        v = "x";
      break;
    default: {
      const std::string d = j.dump(1);
      return d.substr(0, rng() % d.size());
    }
  }
  return j.dump(1);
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
  double share = 1.0;      // of N inputs (DEM-running commands: a small share)
  bool long_runs = false;  // accepted inputs run the DEM: past the limit is long_run, not hang
  std::function<std::string(const std::string&, std::mt19937_64&)> mutate = Mutate;
  // After the run: a failure class ("" for none) the output alone cannot show.
  std::function<std::string()> check = [] { return std::string(); };
};

// The inputs of issue 38's commands, made once: a tiny hopper scene, a study of it with an
// outlet reduction and a shear test, that study's output folder (the report's), a tiny cohesion
// calibration and the tiny shear cell.
struct StudyInputs {
  bool ok = false;
  fs::path scene, shear, study, pristine, calibration;
};

std::string TinyScene(const fs::path& src) {
  std::string scene = Read(src / "studies/scenes/small_free_flowing.toml");
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"count = 1500", "count = 40"},
           {"max_settle_time = 0.3", "max_settle_time = 0.02"},
           {"max_time = 0.6", "max_time = 0.02"},
           {"snapshot_interval = 0.1", "snapshot_interval = 0"},
           {"field_times = \\[0.05\\]", "field_times = [0.01]"}})
    scene = std::regex_replace(scene, std::regex(from), to);
  return scene;
}

StudyInputs MakeStudyInputs(const std::string& silo, const fs::path& src, const fs::path& work) {
  StudyInputs in;
  in.scene = work / "tiny_study_scene.toml";
  Write(in.scene, TinyScene(src));
  const fs::path data = src / "tests/data/hopper";
  fs::copy_file(data / "tiny_cohesive.toml", work / "tiny_cohesive.toml");
  fs::copy_file(data / "tiny_shear.toml", work / "tiny_shear.toml");
  in.shear = work / "tiny_shear.toml";
  in.study = work / "study.toml";
  Write(in.study, "name = \"fuzz\"\nscene = \"" + in.scene.string() +
                      "\"\n[[case]]\nname = \"dry\"\n[[case]]\nname = \"sticky\"\n"
                      "cohesion_energy_density = 2e4\ndischarge = false\n"
                      "[bmin]\ncases = [\"sticky\"]\niterations = 1\n"
                      "[shear_test]\nscene = \"" +
                      in.shear.string() + "\"\ncases = [\"sticky\"]\nseeds = [1, 2]\n");
  in.pristine = work / "study_pristine";
  const Outcome o =
      Run({silo, "study", in.study.string(), "--out", in.pristine.string(), "--quiet"},
          work / "study.log", 300);
  if (o.status != 0) {
    std::fprintf(stderr, "fuzz: the tiny study failed:\n%s\n", o.output.c_str());
    return in;
  }
  in.calibration = work / "calibration.toml";
  Write(in.calibration, "scene = \"" + in.scene.string() +
                            "\"\nstrategy = \"surrogate\"\nk_min = \"1 kJ/m^3\"\n"
                            "k_max = \"50 kJ/m^3\"\nsurrogate_points = 2\nreplicates = 1\n"
                            "max_runs = 3\nmatch = \"mass_flow_bulk\"\n");
  in.ok = true;
  return in;
}

// Any run report written into the study folder the report fuzz copies from.
bool ReportsIn(const fs::path& study_dir) {
  for (const auto& e : fs::recursive_directory_iterator(study_dir))
    if (e.path().filename() == "report.html") return true;
  return false;
}

// Issue 38's six commands. The DEM-running ones share one output folder each, so that a mutated
// input whose runs did not change takes them from the run cache.
void AddIssue38Commands(std::vector<Command>& commands, const std::string& silo,
                        const fs::path& src, const fs::path& work, const StudyInputs& in) {
  const fs::path deck = src / "tests/data/liggghts/tiny_run";
  Command shear{"shear_test", {in.shear}, ".toml", [=](const fs::path& input, const fs::path& out) {
                  fs::copy_file(work / "tiny_cohesive.toml",
                                input.parent_path() / "tiny_cohesive.toml",
                                fs::copy_options::overwrite_existing);
                  return std::vector<std::string>{
                      silo, "dem", "shear-test", input.string(), "--out", out.string(), "--quiet"};
                }};
  shear.share = 0.1;
  shear.long_runs = true;
  shear.mutate = MutateHostile;
  Command study{"study", {in.study}, ".toml", [=](const fs::path& input, const fs::path&) {
                  return std::vector<std::string>{
                      silo,     "study", input.string(), "--out", (work / "study_shared").string(),
                      "--quiet"};
                }};
  study.share = 0.05;
  study.long_runs = true;
  study.limit_s = 30;
  study.mutate = MutateHostile;
  Command calibrate{
      "calibrate_cohesion", {in.calibration}, ".toml", [=](const fs::path& input, const fs::path&) {
        return std::vector<std::string>{silo,
                                        "calibrate",
                                        "cohesion",
                                        input.string(),
                                        "--target-mass-flow",
                                        "0.001",
                                        "--out",
                                        (work / "calibration_shared").string()};
      }};
  // The shared folders hold the outputs: a non-finite value in them is this input's.
  study.check = [dir = work / "study_shared"] {
    return NonFiniteInFiles(dir) ? std::string("nan_output") : std::string();
  };
  calibrate.check = [dir = work / "calibration_shared"] {
    return NonFiniteInFiles(dir) ? std::string("nan_output") : std::string();
  };
  // The tiny scene's runs are too short for mass_flow_bulk, so an accepted input ends at the first
  // run's fit: this command fuzzes the calibration's reading and checks, cheaply.
  calibrate.share = 0.034;
  calibrate.long_runs = true;
  calibrate.limit_s = 30;
  calibrate.mutate = MutateHostile;
  Command import{"import_liggghts",
                 {deck / "frames/frame_18774.dump"},
                 ".dump",
                 [=](const fs::path& input, const fs::path& out) {
                   fs::create_directories(out);
                   fs::copy(deck, out / "deck", fs::copy_options::recursive);
                   fs::copy_file(input, out / "deck/frames/frame_18774.dump",
                                 fs::copy_options::overwrite_existing);
                   return std::vector<std::string>{silo,
                                                   "dem",
                                                   "import",
                                                   "liggghts",
                                                   (out / "deck").string(),
                                                   "--out",
                                                   (out / "run").string()};
                 }};
  import.mutate = MutateDump;
  auto area = std::make_shared<int>(0);
  Command export_deck{
      "export_liggghts",
      {src / "studies/scenes/small_free_flowing.toml", src / "studies/scenes/small_cohesive.toml"},
      ".toml",
      [=](const fs::path& input, const fs::path& out) {
        static const char* const kAreas[] = {"",
                                             "overlap",
                                             "constant nan",
                                             "constant abc",
                                             "constant -1",
                                             "constant 1e-8",
                                             "projection",
                                             "constant 1e300"};
        std::vector<std::string> a{
            silo, "dem", "export", "liggghts", input.string(), "--out", (out / "deck").string()};
        if (const char* c = kAreas[(*area)++ % std::size(kAreas)]; *c) {
          a.push_back("--contact-area");
          a.push_back(c);
        }
        return a;
      }};
  export_deck.mutate = MutateHostile;
  // The report of a moved copy of the study folder with a damaged study.json; every fifth copy
  // is moved without its runs/.
  auto copies = std::make_shared<int>(0);
  Command report{"report",
                 {in.pristine / "study.json"},
                 ".json",
                 [=](const fs::path& input, const fs::path& out) {
                   const fs::path moved = out / "moved/elsewhere/study";
                   fs::create_directories(moved.parent_path());
                   fs::copy(in.pristine, moved, fs::copy_options::recursive);
                   fs::copy_file(input, moved / "study.json", fs::copy_options::overwrite_existing);
                   if ((*copies)++ % 5 == 4) fs::remove_all(moved / "runs");
                   return std::vector<std::string>{silo, "report", moved.string()};
                 }};
  report.share = 0.15;
  report.mutate = MutateJson;
  report.check = [pristine = in.pristine] {
    return ReportsIn(pristine) ? std::string("wrote_elsewhere") : std::string();
  };
  for (Command* c : {&shear, &study, &calibrate, &import, &export_deck, &report})
    commands.push_back(std::move(*c));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr,
                 "usage: fuzz_inputs SILO SOURCE_DIR WORK_DIR N [SEED [MIN_PER_COMMAND]]\n");
    return 2;
  }
  const std::string silo = fs::absolute(argv[1]).string();
  const fs::path src = argv[2], work = fs::absolute(argv[3]);
  const int n = std::atoi(argv[4]);
  const std::uint64_t seed = argc > 5 ? std::stoull(argv[5]) : 16;
  // At least this many inputs for every command, whatever its share of N (scripts/fuzz: 300).
  const int min_inputs = argc > 6 ? std::atoi(argv[6]) : 0;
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
  const StudyInputs study = MakeStudyInputs(silo, src, work);
  if (!study.ok) return 1;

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

  AddIssue38Commands(commands, silo, src, work, study);

  static const std::regex located(
      R"(\.(toml|csv|bin|packing|json|dump|txt)(:[0-9]+)?: |section '|checkpoint '|--[a-z-]+')");
  bool failed = false;
  std::mt19937_64 rng(seed);
  for (auto& c : commands) {
    std::map<std::string, int> count;
    std::string example_failure;
    const int inputs = std::max(min_inputs, int(std::lround(c.share * n)));
    const auto started = std::chrono::steady_clock::now();
    for (int i = 0; i < inputs; ++i) {
      const fs::path base = c.inputs[std::size_t(i) % c.inputs.size()];
      const fs::path dir = work / c.name / std::to_string(i);
      fs::create_directories(dir);
      const fs::path input = dir / ("input" + c.extension);
      if (c.name == "dem_resume")
        Write(input, MutateCheckpoint(checkpoint, rng));
      else
        Write(input, c.mutate(Read(base), rng));
      // Shear-test CSVs and scene files name no other files; a TOML shear test may name its CSV.
      const fs::path out = dir / "out";
      const Outcome o = Run(c.argv(input, out), dir / "log.txt", c.limit_s);
      std::string cls = c.check();
      if (!cls.empty())
        ;  // a failure the command's own check found (a report written into another folder)
      else if (o.status == -1)
        cls = c.long_runs ? "long_run" : "hang";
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
      const bool bad =
          cls == "hang" || cls == "crash" || cls == "nan_output" || cls == "wrote_elsewhere";
      if (bad) {
        failed = true;
        if (example_failure.empty())
          example_failure = dir.string() + ": " + cls + ": " + o.output.substr(0, 300);
      } else if (cls != "rejected_no_location") {
        fs::remove_all(dir);  // keep only what needs a look
      }
    }
    for (const char* cls : {"rejected", "rejected_no_location", "accepted", "nan_output", "crash",
                            "hang", "long_run", "wrote_elsewhere"})
      std::printf("fuzz %-16s %-22s %d\n", c.name.c_str(), cls, count[cls]);
    std::printf("fuzz %-16s %d inputs, seed %llu, %.1f s\n", c.name.c_str(), inputs,
                static_cast<unsigned long long>(seed),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
    if (!example_failure.empty()) std::printf("  first failure: %s\n", example_failure.c_str());
  }
  return failed ? 1 : 0;
}
