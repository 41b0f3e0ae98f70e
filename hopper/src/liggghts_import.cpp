#include "silo/hopper/liggghts_import.hpp"
#include "silo/hopper/run_record.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "liggghts_deck_info.hpp"
#include "silo/core/atomic_file.hpp"
#include "silo/core/csv.hpp"
#include "silo/core/error.hpp"
#include "silo/dem/analysis/coarse_graining.hpp"
#include "silo/dem/analysis/flow_state.hpp"
#include "silo/dem/analysis/outlet_meter.hpp"
#include "silo/dem/analysis/plane_coarse_graining.hpp"
#include "silo/dem/analysis/vtk_writer.hpp"
#include "silo/hopper/hopper_builder.hpp"
#include "silo/hopper/scene_io.hpp"

namespace silo::hopper {

namespace {

namespace fs = std::filesystem;
using dem::analysis::ParticleView;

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
  LineReader(const std::string& text, std::string source) : text_(text), source_(std::move(source)) {}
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
    if (!line.starts_with(prefix)) Fail(std::string(line), fmt::format("must start with '{}'", prefix));
  }
  [[noreturn]] void Fail(const std::string& value, const std::string& rule, const std::string& key = "") const {
    throw InputError({source_, line_}, key, Abbreviate(value), rule);
  }
  double Number(std::string_view word, const std::string& column) const {
    double v = 0;
    const auto r = std::from_chars(word.data(), word.data() + word.size(), v);
    if (r.ec != std::errc() || r.ptr != word.data() + word.size() || !std::isfinite(v))
      Fail(std::string(word), "must be a finite number", column);
    return v;
  }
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

ParticleView View(const LiggghtsDumpFrame& f) {
  ParticleView v;
  v.x = f.x;
  v.y = f.y;
  v.z = f.z;
  v.vx = f.vx;
  v.vy = f.vy;
  v.vz = f.vz;
  v.radius = f.radius;
  v.mass = f.mass;
  v.id = f.id;
  v.wx = f.wx;
  v.wy = f.wy;
  v.wz = f.wz;
  return v;
}

int GridBins(double extent, double bin) {  // as hopper_run.cpp
  const double bins = extent / bin;
  return bins >= 4000.0 ? 4000 : std::max(4, static_cast<int>(bins >= 0 ? bins : 0.0));
}

std::int64_t ReadStepFile(const std::string& path) {
  const std::string text = ReadFile(path);
  const auto w = Words(text.substr(0, text.find('\n')));
  double v = 0;
  if (w.size() != 1 || std::from_chars(w[0].data(), w[0].data() + w[0].size(), v).ec != std::errc() || !(v >= 0))
    throw InputError({path, 1}, "", Abbreviate(text), "must hold one step number >= 0");
  return static_cast<std::int64_t>(std::llround(v));
}

// The measurements of one run over the frames: the same state and order as HopperRunner
// (hopper_run.cpp): outputs and end condition at the start of each interval, a sample at its end.
class FrameMeasurer {
 public:
  FrameMeasurer(const HopperScene& scene, const LiggghtsDeckInfo& info, std::string dir)
      : scene_(scene),
        info_(info),
        dir_(std::move(dir)),
        zone_{0.0, scene.geometry.OutletRadius(), scene.output.zone_height * scene.particles.MeanDiameter(),
              scene.geometry.IsSlot() ? dem::analysis::OutletShape::kSlot : dem::analysis::OutletShape::kDisc,
              scene.geometry.depth},
        counter_(zone_),
        no_flow_(scene.discharge.no_flow_velocity, scene.discharge.no_flow_hold),
        pvd_(dir_ + "/particles.pvd") {
    bins_ = scene.geometry.IsSlot() ? 2 * scene.output.radial_bins : scene.output.radial_bins;
    interval_ = double(info.sample_steps) * info.time_step;
    field_times_ = scene.output.field_times;
    std::sort(field_times_.begin(), field_times_.end());
  }

  void Open(const LiggghtsDumpFrame& f) {
    initial_mass_ = 0;
    for (double m : f.mass) initial_mass_ += m;
    counter_.Update(View(f));
  }

  // Outputs due at t and the end condition (empty: go on), as HopperRunner::Discharge.
  std::string AtIntervalStart(double t, const LiggghtsDumpFrame& f) {
    WriteOutputsAt(t, f);
    return EndCondition(t, f);
  }

  void Sample(double t, const LiggghtsDumpFrame& f) {
    const ParticleView view = View(f);
    const auto sample = dem::analysis::MeasureOutletZone(view, zone_);
    const double crossed = counter_.Update(view);
    const auto [sum, count] = scene_.geometry.IsSlot() ? dem::analysis::SampleSlotProfile(view, zone_, bins_)
                                                       : dem::analysis::SampleRadialProfile(view, zone_, bins_);
    profile_sum_.insert(profile_sum_.end(), sum.begin(), sum.end());
    profile_n_.insert(profile_n_.end(), count.begin(), count.end());
    double vm = 0;
    for (double vz : f.vz) vm += -vz;
    vm = f.size() > 0 ? vm / double(f.size()) : 0.0;
    if (double(f.size()) >= scene_.discharge.empty_fraction * double(info_.particles)) no_flow_.Update(t, vm);
    ts_.push_back(t);
    v_out_.push_back(sample.v_outlet);
    mass_flow_.push_back(crossed / interval_);
    discharged_.push_back(counter_.total_mass());
    left_.push_back(double(f.size()));
    solid_.push_back(sample.solid_fraction);
    v_mean_.push_back(vm);
    in_zone_.push_back(double(sample.particles_in_zone));
  }

  // The summary and the profile, as HopperRunner::Finish; returns the JSON to extend.
  nlohmann::json Finish(RunSummary& out, const LiggghtsDumpFrame& last) {
    out.arched = no_flow_.arched();
    out.arched_at = no_flow_.arched_at();
    out.particles = info_.particles;
    dem::analysis::StationaryWindowOptions wopt;
    wopt.min_duration = ts_.empty() ? 0.0 : std::max(10.0 * interval_, 0.2 * ts_.back());
    const auto window = dem::analysis::DetectStationaryWindow(ts_, v_out_, wopt);
    out.stationary_found = window.found && !out.arched;
    const bool slot = scene_.geometry.IsSlot();
    CsvWriter profile = slot ? CsvWriter({"x", "x_over_half_width", "v_axial", "samples"})
                             : CsvWriter({"r", "v_axial", "samples"});
    if (out.stationary_found) {
      out.stationary_start = window.t_start;
      out.stationary_end = window.t_end;
      double mf = 0, sf = 0;
      for (std::size_t i = window.first; i <= window.last; ++i) {
        mf += mass_flow_[i];
        sf += solid_[i];
      }
      const double n = double(window.last - window.first + 1);
      out.v_outlet_steady = window.mean;
      out.mass_flow_steady = mf / n;
      out.outlet_porosity = 1.0 - sf / n;
      const double v76 = std::tanh(1.0) * window.mean;
      for (std::size_t i = 0; i < ts_.size(); ++i)
        if (v_out_[i] >= v76) {
          const double v0 = i > 0 ? v_out_[i - 1] : 0.0, t0 = i > 0 ? ts_[i - 1] : 0.0;
          out.t76_measured = t0 + (ts_[i] - t0) * (v76 - v0) / (v_out_[i] - v0);
          break;
        }
      for (int k = 0; k < bins_; ++k) {
        double sum = 0, count = 0;
        for (std::size_t i = window.first; i <= window.last; ++i) {
          sum += profile_sum_[i * bins_ + k];
          count += profile_n_[i * bins_ + k];
        }
        if (slot) {
          const double x = -zone_.outlet_radius + (k + 0.5) * 2.0 * zone_.outlet_radius / bins_;
          profile.AddRow({x, x / zone_.outlet_radius, count > 0 ? sum / count : 0.0, count});
        } else {
          profile.AddRow({(k + 0.5) * zone_.outlet_radius / bins_, count > 0 ? sum / count : 0.0, count});
        }
      }
    }
    profile.Write(dir_ + (slot ? "/slot_profile.csv" : "/radial_profile.csv"));
    CsvWriter csv({"t", "v_outlet", "mass_flow", "discharged_mass", "particles_left", "outlet_solid_fraction",
                   "v_mean_axial", "particles_in_zone"});
    for (std::size_t i = 0; i < ts_.size(); ++i)
      csv.AddRow({ts_[i], v_out_[i], mass_flow_[i], discharged_[i], left_[i], solid_[i], v_mean_[i], in_zone_[i]});
    csv.Write(dir_ + "/timeseries.csv");
    out.discharged_mass = counter_.total_mass();
    out.initial_mass = initial_mass_;
    out.remaining_mass = 0;
    for (double m : last.mass) out.remaining_mass += m;
    nlohmann::json window_json =
        out.stationary_found ? nlohmann::json{{"t_start", out.stationary_start}, {"t_end", out.stationary_end}}
                             : nlohmann::json{{"found", false}, {"reason", out.arched ? "arched" : window.reason}};
    return window_json;
  }

  std::size_t samples() const { return ts_.size(); }

 private:
  std::string EndCondition(double t, const LiggghtsDumpFrame& f) const {
    const auto& d = scene_.discharge;
    if (t >= d.max_time - 0.5 * interval_) return "max_time reached";
    if (f.size() == 0) return "hopper empty";
    if (d.end == DischargeEnd::kEmpty && double(f.size()) < d.empty_fraction * double(info_.particles))
      return "hopper empty (below empty_fraction)";
    if (no_flow_.arched() && d.end != DischargeEnd::kTime)
      return fmt::format("arched at t = {:.4g} s (no flow for {} s)", no_flow_.arched_at(), d.no_flow_hold);
    if (d.end == DischargeEnd::kStationary && ts_.size() > 20) {
      dem::analysis::StationaryWindowOptions w;
      w.min_duration = d.stationary_duration;
      const auto window = dem::analysis::DetectStationaryWindow(ts_, v_out_, w);
      if (window.found && window.last + 3 >= ts_.size()) return "stationary flow reached";
    }
    return "";
  }

  void WriteOutputsAt(double t, const LiggghtsDumpFrame& f) {
    const double snap = scene_.output.snapshot_interval;
    if (snap > 0 && t >= next_snapshot_ - 1e-12) {
      const std::string name = fmt::format("particles_{:05d}.vtu", snapshot_index_++);
      dem::analysis::WriteParticlesVtu(dir_ + "/" + name, View(f));
      pvd_.Add(t, name);
      next_snapshot_ += snap;
      if (!(next_snapshot_ > t - 1e-12)) next_snapshot_ = (std::floor(t / snap) + 1.0) * snap;
    }
    while (next_field_ < field_times_.size() && t >= field_times_[next_field_] - 0.5 * interval_) {
      const double d = scene_.particles.MeanDiameter();
      const std::string path = dir_ + fmt::format("/fields_t{:.4f}.csv", field_times_[next_field_]);
      ++next_field_;
      if (scene_.geometry.IsSlot()) {
        dem::analysis::PlaneGrid grid;
        grid.x_max = scene_.geometry.TopRadius();
        grid.x_min = -grid.x_max;
        grid.width = scene_.output.field_width * d;
        grid.x_bins = GridBins(grid.x_max - grid.x_min, 0.5 * d);
        grid.z_min = 0.0;
        grid.z_max = std::max(info_.wall_top, 4 * grid.width);
        grid.z_bins = GridBins(grid.z_max, 0.5 * d);
        grid.depth = scene_.geometry.depth;
        dem::analysis::CoarseGrainPlane(View(f), grid).WriteCsv(path);
        continue;
      }
      dem::analysis::AxisymmetricGrid grid;
      grid.r_max = scene_.geometry.TopRadius();
      grid.width = scene_.output.field_width * d;
      grid.r_bins = GridBins(grid.r_max, 0.5 * d);
      grid.z_min = 0.0;
      grid.z_max = std::max(info_.wall_top, 4 * grid.width);
      grid.z_bins = GridBins(grid.z_max, 0.5 * d);
      dem::analysis::CoarseGrain(View(f), grid).WriteCsv(path);
    }
  }

  const HopperScene& scene_;
  const LiggghtsDeckInfo& info_;
  std::string dir_;
  dem::analysis::OutletZone zone_;
  dem::analysis::OutletCrossingCounter counter_;
  dem::analysis::NoFlowDetector no_flow_;
  dem::analysis::PvdSeries pvd_;
  int bins_ = 10;
  double interval_ = 0;
  std::vector<double> field_times_;
  std::size_t next_field_ = 0;
  double next_snapshot_ = 0;
  std::uint64_t snapshot_index_ = 0;
  double initial_mass_ = 0;
  std::vector<double> ts_, v_out_, mass_flow_, discharged_, left_, solid_, v_mean_, in_zone_;
  std::vector<double> profile_sum_, profile_n_;
};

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
  }
  in.Expect("ITEM: BOX BOUNDS");
  for (int k = 0; k < 3; ++k) in.Next("a box bound");
  const std::string_view header = in.Next("ITEM: ATOMS");
  if (!header.starts_with("ITEM: ATOMS")) in.Fail(std::string(header), "must start with 'ITEM: ATOMS'");
  const auto names = Words(header.substr(11));
  const char* required[] = {"id", "x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz", "radius", "mass"};
  std::map<std::string, std::size_t, std::less<>> column;
  for (std::size_t i = 0; i < names.size(); ++i) column[std::string(names[i])] = i;
  for (const char* r : required)
    if (!column.count(r))
      in.Fail(std::string(header), fmt::format("column '{}' missing: the deck dumps id type x y z vx vy vz omegax "
                                               "omegay omegaz radius mass", r));
  std::vector<std::vector<double>*> out = {nullptr, &f.x, &f.y, &f.z, &f.vx, &f.vy, &f.vz, &f.wx, &f.wy, &f.wz,
                                           &f.radius, &f.mass};
  for (auto* v : out)
    if (v) v->reserve(n);
  f.id.reserve(n);
  for (std::size_t a = 0; a < n; ++a) {
    const auto w = Words(in.Next(fmt::format("atom {} of {}", a + 1, n).c_str()));
    if (w.size() != names.size())
      in.Fail("", fmt::format("{} values: must be {} (one per column of ITEM: ATOMS)", w.size(), names.size()));
    const std::int64_t id = in.Integer(w[column.find("id")->second], "id");
    if (id < 1 || id > std::int64_t(UINT32_MAX)) in.Fail(std::to_string(id), "must be in [1, 2^32 - 1]", "id");
    f.id.push_back(std::uint32_t(id - 1));
    for (std::size_t c = 1; c < std::size(required); ++c)
      out[c]->push_back(in.Number(w[column.find(required[c])->second], required[c]));
    if (!(f.radius.back() > 0) || !(f.mass.back() > 0)) in.Fail("", "radius and mass must be > 0", "radius");
  }
  return f;
}

LiggghtsDumpFrame ReadLiggghtsDump(const std::string& path) { return ParseLiggghtsDump(ReadFile(path), path); }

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
      throw InputError({e.path().string(), 0}, "", name, "frame files must be named frame_<step>.dump");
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
      throw Error(fmt::format("{}/{} missing: the LIGGGHTS run did not finish (see {}/screen.txt and log.liggghts)",
                              deck_dir, f, deck_dir));
  const std::int64_t open_step = ReadStepFile(deck_dir + "/open_step.txt");
  const bool settled = fs::exists(fs::path(deck_dir) / "settled.txt") && ReadStepFile(deck_dir + "/settled.txt") == 1;
  const std::vector<std::string> paths = ListLiggghtsFrames(deck_dir);
  if (paths.empty()) throw Error(deck_dir + "/frames: no frame_<step>.dump files: the LIGGGHTS run wrote no dumps");
  fs::create_directories(out_dir);
  WriteHopperVtp(out_dir + "/hopper.vtp", scene, info.wall_top);

  FrameMeasurer m(scene, info, out_dir);
  RunSummary out;
  double particle_steps = double(info.particles) * double(open_step);  // the settle kept every particle
  LiggghtsDumpFrame frame;
  std::size_t k = 0;
  for (; k < paths.size(); ++k) {  // the first frame at the opening
    frame = ReadLiggghtsDump(paths[k]);
    if (frame.step >= open_step) break;
  }
  if (k == paths.size() || frame.step != open_step)
    throw Error(fmt::format("{}: no frame at the opening step {} (open_step.txt)", deck_dir + "/frames", open_step));
  m.Open(frame);
  std::int64_t last_step = frame.step;
  std::string end;
  for (;;) {
    const double t = double(frame.step - open_step) * info.time_step;
    end = m.AtIntervalStart(t, frame);
    if (!end.empty()) break;
    if (++k >= paths.size()) {
      end = "LIGGGHTS stopped before silo's end condition (last frame)";
      break;
    }
    LiggghtsDumpFrame next = ReadLiggghtsDump(paths[k]);
    if (next.step != frame.step + info.sample_steps)
      throw Error(fmt::format("{}: step {} follows step {}: frames must be {} steps apart (silo_deck.json sample_steps)",
                              paths[k], next.step, frame.step, info.sample_steps));
    particle_steps += double(frame.size()) * double(info.sample_steps);
    frame = std::move(next);
    last_step = frame.step;
    m.Sample(double(frame.step - open_step) * info.time_step, frame);
  }
  out.completed = true;
  out.end_reason = end;
  const nlohmann::json window = m.Finish(out, frame);

  double lig_wall = 0;
  nlohmann::json wall_json = nullptr;
  if (fs::exists(fs::path(deck_dir) / "wall_time.json")) {
    try {
      wall_json = nlohmann::json::parse(ReadFile(deck_dir + "/wall_time.json"));
      lig_wall = wall_json.value("wall_time_s", 0.0);
    } catch (const nlohmann::json::exception& e) {
      throw InputError({deck_dir + "/wall_time.json", 0}, "wall_time_s", "", std::string("not valid JSON: ") + e.what());
    }
  }
  const double import_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.steps = last_step;
  out.wall_time_s = lig_wall;
  out.particle_steps = particle_steps;
  out.particle_steps_per_second = lig_wall > 0 ? particle_steps / lig_wall : 0.0;
  RunRecord r = RecordOfRun(scene, out, info.time_step_report, info.wall_top,
                            scene.output.zone_height * scene.particles.MeanDiameter());
  r.engine = "liggghts";
  if (!out.stationary_found && window.contains("reason")) r.stationary_reason = window.at("reason").get<std::string>();
  r.settle_steps = open_step;
  r.settled = settled;
  r.settle_time = double(open_step) * info.time_step;
  r.packing_reused = false;
  r.threads = 1;
  r.removed_mass = out.initial_mass - out.remaining_mass;
  r.engine_json =
      nlohmann::json{{"deck", fs::absolute(deck_dir).lexically_normal().string()},
                     {"processes", wall_json.is_object() ? wall_json.value("processes", info.processes) : info.processes},
                     {"facets", info.facets},
                     {"rings", info.rings},
                     {"contact_area", info.contact_area},
                     {"curvature_deg", info.curvature_deg},
                     {"not_represented", info.missing},
                     {"frames", m.samples() + 1},
                     {"import_wall_time_s", import_wall}}
          .dump();
  WriteRunRecord(r, out_dir + "/summary.json");
  return out;
}

}  // namespace silo::hopper
