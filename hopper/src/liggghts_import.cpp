#include "silo/hopper/liggghts_import.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <unordered_map>

#include "liggghts_deck_info.hpp"
#include "silo/core/atomic_file.hpp"
#include "silo/core/error.hpp"
#include "silo/hopper/discharge_measurement.hpp"
#include "silo/hopper/hopper_builder.hpp"
#include "silo/hopper/run_record.hpp"
#include "silo/hopper/scene_io.hpp"

namespace silo::hopper {

namespace {

namespace fs = std::filesystem;
using analysis::ParticleView;

// Splits a line into whitespace-separated words (views into `line`).
std::vector<std::string_view> Words(std::string_view line) {
  std::vector<std::string_view> w;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > start) w.push_back(line.substr(start, i - start));
  }
  return w;
}

class LineReader {
 public:
  LineReader(const std::string& text, std::string source)
      : text_(text), source_(std::move(source)) {}
  // The next line; InputError if the file ends where `expected` was due.
  std::string_view Next(const char* expected) {
    if (pos_ >= text_.size()) Fail("", fmt::format("file ends where {} was expected", expected));
    const std::size_t end = std::min(text_.find('\n', pos_), text_.size());
    const std::string_view line(text_.data() + pos_, end - pos_);
    pos_ = end + 1;
    ++line_;
    return line;
  }
  void Expect(std::string_view prefix) {
    const std::string_view line = Next(std::string(prefix).c_str());
    if (!line.starts_with(prefix))
      Fail(std::string(line), fmt::format("must start with '{}'", prefix));
  }
  [[noreturn]] void Fail(const std::string& value, const std::string& rule,
                         const std::string& key = "") const {
    throw InputError({source_, line_}, key, Abbreviate(value), rule);
  }
  double Number(std::string_view word, const std::string& column) const {
    double v = 0;
    const auto r = std::from_chars(word.data(), word.data() + word.size(), v);
    if (r.ec != std::errc() || r.ptr != word.data() + word.size() || !std::isfinite(v))
      Fail(std::string(word), "must be a finite number", column);
    return v;
  }
  int Line() const { return line_; }
  std::size_t BytesLeft() const { return pos_ < text_.size() ? text_.size() - pos_ : 0; }
  std::int64_t Integer(std::string_view word, const std::string& column) const {
    std::int64_t v = 0;
    const auto r = std::from_chars(word.data(), word.data() + word.size(), v);
    if (r.ec != std::errc() || r.ptr != word.data() + word.size() || v < 0)
      Fail(std::string(word), "must be a whole number >= 0", column);
    return v;
  }

 private:
  const std::string& text_;
  std::string source_;
  std::size_t pos_ = 0;
  int line_ = 0;
};

constexpr std::size_t kMinAtomLineBytes = 24;
constexpr int kFirstAtomLine = 10;  // after the 9 header lines ParseLiggghtsDump expects

// Each atom's density (mass over its sphere's volume) is the scene's particle material's, as the
// deck wrote it (Atoms: diameter density): a mass of 1e308 made the discharged mass infinite.
void CheckFrameMasses(const LiggghtsDumpFrame& f, const HopperScene& scene,
                      const std::string& path) {
  const double rho = scene.materials.at(scene.MaterialIndex(scene.particles.material)).density;
  for (std::size_t a = 0; a < f.size(); ++a) {
    const double density = f.mass[a] / (4.0 / 3.0 * std::numbers::pi * std::pow(f.radius[a], 3));
    if (!(std::abs(density - rho) <= 0.01 * rho))
      throw InputError({path, kFirstAtomLine + int(a)}, "mass", fmt::format("{:g}", f.mass[a]),
                       fmt::format("gives a density of {:.4g} kg/m^3 for radius {:g} m; the "
                                   "scene's particle material has {:g} kg/m^3 (within 1 %)",
                                   density, f.radius[a], rho));
  }
}

ParticleView View(const LiggghtsDumpFrame& p) { return analysis::ViewOfArrays(p); }

double TotalMass(const LiggghtsDumpFrame& f) {
  double m = 0;
  for (double mass : f.mass) m += mass;
  return m;
}

std::int64_t ReadStepFile(const std::string& path) {
  const std::string text = ReadFile(path);
  const auto w = Words(text.substr(0, text.find('\n')));
  double v = 0;
  if (w.size() != 1 ||
      std::from_chars(w[0].data(), w[0].data() + w[0].size(), v).ec != std::errc() || !(v >= 0))
    throw InputError({path, 1}, "", Abbreviate(text), "must hold one step number >= 0");
  return static_cast<std::int64_t>(std::llround(v));
}

}  // namespace

LiggghtsDumpFrame ParseLiggghtsDump(const std::string& text, const std::string& source) {
  LineReader in(text, source);
  LiggghtsDumpFrame f;
  in.Expect("ITEM: TIMESTEP");
  {
    const auto w = Words(in.Next("the step"));
    if (w.size() != 1) in.Fail("", "must hold the step number", "TIMESTEP");
    f.step = in.Integer(w[0], "TIMESTEP");
  }
  in.Expect("ITEM: NUMBER OF ATOMS");
  std::size_t n = 0;
  {
    const auto w = Words(in.Next("the number of atoms"));
    if (w.size() != 1) in.Fail("", "must hold the number of atoms", "NUMBER OF ATOMS");
    n = std::size_t(in.Integer(w[0], "NUMBER OF ATOMS"));
    // Each atom is a line of at least the 12 required columns, a digit and a blank each: a count
    // the rest of the file cannot hold is refused before anything is reserved for it (1e15 was
    // std::bad_alloc).
    if (n > in.BytesLeft() / kMinAtomLineBytes)
      in.Fail(std::string(w[0]),
              fmt::format("the {} bytes after it hold at most {} atom lines", in.BytesLeft(),
                          in.BytesLeft() / kMinAtomLineBytes),
              "NUMBER OF ATOMS");
  }
  in.Expect("ITEM: BOX BOUNDS");
  for (int k = 0; k < 3; ++k) in.Next("a box bound");
  const std::string_view header = in.Next("ITEM: ATOMS");
  if (!header.starts_with("ITEM: ATOMS"))
    in.Fail(std::string(header), "must start with 'ITEM: ATOMS'");
  const auto names = Words(header.substr(11));
  const char* required[] = {"id", "x",      "y",      "z",      "vx",     "vy",
                            "vz", "omegax", "omegay", "omegaz", "radius", "mass"};
  std::map<std::string, std::size_t, std::less<>> column;
  for (std::size_t i = 0; i < names.size(); ++i) column[std::string(names[i])] = i;
  for (const char* r : required)
    if (!column.count(r))
      in.Fail(std::string(header),
              fmt::format("column '{}' missing: the deck dumps id type x y z vx vy vz omegax "
                          "omegay omegaz radius mass",
                          r));
  std::vector<std::vector<double>*> out = {nullptr, &f.x,  &f.y,  &f.z,  &f.vx,     &f.vy,
                                           &f.vz,   &f.wx, &f.wy, &f.wz, &f.radius, &f.mass};
  for (auto* v : out)
    if (v) v->reserve(n);
  f.id.reserve(n);
  std::unordered_map<std::uint32_t, int> line_of_id;  // a repeated id would merge two spheres
  for (std::size_t a = 0; a < n; ++a) {
    const auto w = Words(in.Next(fmt::format("atom {} of {}", a + 1, n).c_str()));
    if (w.size() != names.size())
      in.Fail("", fmt::format("{} values: must be {} (one per column of ITEM: ATOMS)", w.size(),
                              names.size()));
    const std::int64_t id = in.Integer(w[column.find("id")->second], "id");
    if (id < 1 || id > std::int64_t(UINT32_MAX))
      in.Fail(std::to_string(id), "must be in [1, 2^32 - 1]", "id");
    if (const auto [it, fresh] = line_of_id.emplace(std::uint32_t(id - 1), in.Line()); !fresh)
      in.Fail(std::to_string(id), fmt::format("atom id repeated (also on line {})", it->second),
              "id");
    f.id.push_back(std::uint32_t(id - 1));
    for (std::size_t c = 1; c < std::size(required); ++c)
      out[c]->push_back(in.Number(w[column.find(required[c])->second], required[c]));
    if (!(f.radius.back() > 0) || !(f.mass.back() > 0))
      in.Fail("", "radius and mass must be > 0", "radius");
  }
  return f;
}

LiggghtsDumpFrame ReadLiggghtsDump(const std::string& path) {
  return ParseLiggghtsDump(ReadFile(path), path);
}

std::vector<std::string> ListLiggghtsFrames(const std::string& deck_dir) {
  std::vector<std::pair<std::int64_t, std::string>> frames;
  const fs::path dir = fs::path(deck_dir) / "frames";
  if (!fs::is_directory(dir)) return {};
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (!name.starts_with("frame_") || !name.ends_with(".dump")) continue;
    const std::string digits = name.substr(6, name.size() - 11);
    std::int64_t step = 0;
    const auto r = std::from_chars(digits.data(), digits.data() + digits.size(), step);
    if (r.ec != std::errc() || r.ptr != digits.data() + digits.size())
      throw InputError({e.path().string(), 0}, "", name,
                       "frame files must be named frame_<step>.dump");
    frames.emplace_back(step, e.path().string());
  }
  std::sort(frames.begin(), frames.end());
  std::vector<std::string> paths;
  for (auto& [step, path] : frames) paths.push_back(std::move(path));
  return paths;
}

RunSummary ImportLiggghtsRun(const std::string& deck_dir, const std::string& out_dir) {
  const auto start = std::chrono::steady_clock::now();
  const LiggghtsDeckInfo info = ReadDeckInfo(deck_dir + "/silo_deck.json");
  HopperScene scene = ReadScene(deck_dir + "/scene.toml");
  if (!info.scene_file.empty()) scene.source = info.scene_file;
  for (const char* f : {"open_step.txt", "done.txt"})
    if (!fs::exists(fs::path(deck_dir) / f))
      throw Error(fmt::format(
          "{}/{} missing: the LIGGGHTS run did not finish (see {}/screen.txt and log.liggghts)",
          deck_dir, f, deck_dir));
  const std::int64_t open_step = ReadStepFile(deck_dir + "/open_step.txt");
  const bool settled = fs::exists(fs::path(deck_dir) / "settled.txt") &&
                       ReadStepFile(deck_dir + "/settled.txt") == 1;
  const std::vector<std::string> paths = ListLiggghtsFrames(deck_dir);
  if (paths.empty())
    throw Error(deck_dir + "/frames: no frame_<step>.dump files: the LIGGGHTS run wrote no dumps");
  fs::create_directories(out_dir);
  WriteHopperVtp(out_dir + "/hopper.vtp", scene, info.wall_top);

  // The same measurement as a silo run (DischargeMeasurement), in the same order: outputs and the
  // end condition at the start of each interval, a sample at its end.
  DischargeMeasurement m(scene, info.particles, double(info.sample_steps) * info.time_step,
                         out_dir);
  OutputSchedule outputs;
  RunSummary out;
  double particle_steps =
      double(info.particles) * double(open_step);  // the settle kept every particle
  LiggghtsDumpFrame frame;
  std::size_t k = 0;
  for (; k < paths.size(); ++k) {  // the first frame at the opening
    frame = ReadLiggghtsDump(paths[k]);
    CheckFrameMasses(frame, scene, paths[k]);
    if (frame.step >= open_step) break;
  }
  if (k == paths.size() || frame.step != open_step)
    throw Error(fmt::format("{}: no frame at the opening step {} (open_step.txt)",
                            deck_dir + "/frames", open_step));
  m.Open(View(frame));
  out.initial_mass = TotalMass(frame);
  std::int64_t last_step = frame.step;
  std::string end;
  for (;;) {
    const double t = double(frame.step - open_step) * info.time_step;
    m.WriteOutputsAt(t, View(frame), info.wall_top, outputs);
    end = m.EndCondition(t, frame.size());
    if (!end.empty()) break;
    if (++k >= paths.size()) {
      end = "LIGGGHTS stopped before silo's end condition (last frame)";
      break;
    }
    LiggghtsDumpFrame next = ReadLiggghtsDump(paths[k]);
    CheckFrameMasses(next, scene, paths[k]);
    if (next.step != frame.step + info.sample_steps)
      throw Error(
          fmt::format("{}: step {} follows step {}: frames must be {} steps apart (silo_deck.json "
                      "sample_steps)",
                      paths[k], next.step, frame.step, info.sample_steps));
    particle_steps += double(frame.size()) * double(info.sample_steps);
    frame = std::move(next);
    last_step = frame.step;
    m.Sample(double(frame.step - open_step) * info.time_step, View(frame));
  }
  out.completed = true;
  out.end_reason = end;
  out.particles = info.particles;
  const std::string stationary_reason = m.Finish(out);
  m.WriteTimeseries();
  out.remaining_mass = TotalMass(frame);

  double lig_wall = 0;
  nlohmann::json wall_json = nullptr;
  if (fs::exists(fs::path(deck_dir) / "wall_time.json")) {
    try {
      wall_json = nlohmann::json::parse(ReadFile(deck_dir + "/wall_time.json"));
      lig_wall = wall_json.value("wall_time_s", 0.0);
    } catch (const nlohmann::json::exception& e) {
      throw InputError({deck_dir + "/wall_time.json", 0}, "wall_time_s", "",
                       std::string("not valid JSON: ") + e.what());
    }
  }
  const double import_wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.steps = last_step;
  out.wall_time_s = lig_wall;
  out.particle_steps = particle_steps;
  out.particle_steps_per_second = lig_wall > 0 ? particle_steps / lig_wall : 0.0;
  RunRecord r = RecordOfRun(scene, out, info.time_step_report, info.wall_top,
                            scene.output.zone_height * scene.particles.MeanDiameter());
  r.engine = "liggghts";
  r.stationary_reason = stationary_reason;
  r.settle_steps = open_step;
  r.settled = settled;
  r.settle_time = double(open_step) * info.time_step;
  r.packing_reused = false;
  r.threads = 1;
  r.removed_mass = out.initial_mass - out.remaining_mass;
  r.engine_json = nlohmann::json{
      {"deck", fs::absolute(deck_dir).lexically_normal().string()},
      {"processes",
       wall_json.is_object() ? wall_json.value("processes", info.processes) : info.processes},
      {"facets", info.facets},
      {"rings", info.rings},
      {"contact_area", info.contact_area},
      {"curvature_deg", info.curvature_deg},
      {"not_represented", info.missing},
      {"frames", m.series().size() + 1},
      {"import_wall_time_s",
       import_wall}}.dump();
  WriteRunRecord(r, out_dir + "/summary.json");
  return out;
}

}  // namespace silo::hopper
