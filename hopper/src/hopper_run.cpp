#include "silo/hopper/hopper_run.hpp"
#include "silo/hopper/run_record.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "silo/core/atomic_file.hpp"
#include "silo/core/checkpoint_file.hpp"
#include "silo/core/constants.hpp"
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
using Clock = std::chrono::steady_clock;

ParticleView View(const dem::Particles& p) {
  ParticleView v;
  v.x = p.x;
  v.y = p.y;
  v.z = p.z;
  v.vx = p.vx;
  v.vy = p.vy;
  v.vz = p.vz;
  v.radius = p.radius;
  v.mass = p.mass;
  v.id = p.id;
  v.wx = p.wx;
  v.wy = p.wy;
  v.wz = p.wz;
  return v;
}

// Bins of the coarse-graining grids: one per `bin` over `extent`, at least 4, at most 4000 (the
// scene's bounds keep real hoppers far below; the cap keeps the grid's size bounded regardless).
int GridBins(double extent, double bin) {
  const double bins = extent / bin;
  return bins >= 4000.0 ? 4000 : std::max(4, static_cast<int>(bins >= 0 ? bins : 0.0));
}

double MeanAxialVelocity(const dem::Particles& p) {
  if (p.empty()) return 0.0;
  double s = 0;
  for (double vz : p.vz) s += -vz;
  return s / double(p.size());
}

class Progress {
 public:
  explicit Progress(bool enabled) : enabled_(enabled), tty_(isatty(fileno(stderr)) != 0) {}
  void Report(const std::string& phase, double t, double t_end, double discharged, double rate) {
    if (!enabled_) return;
    const auto now = Clock::now();
    const double since = std::chrono::duration<double>(now - last_).count();
    if (since < (tty_ ? 0.2 : 10.0)) return;
    last_ = now;
    const double fraction = t_end > 0 ? std::clamp(t / t_end, 0.0, 1.0) : 0.0;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double eta = fraction > 0.01 ? elapsed * (1 - fraction) / fraction : 0.0;
    const int width = 30, filled = static_cast<int>(fraction * width);
    const std::string line =
        fmt::format("{:<9} [{}{}] t = {:.4f} s, discharged {:.4g} kg, {:.3g} particle-steps/s, ETA {:.0f} s",
                    phase, std::string(filled, '#'), std::string(width - filled, '.'), t, discharged, rate, eta);
    if (tty_) std::fprintf(stderr, "\r%s   ", line.c_str());
    else std::fprintf(stderr, "%s\n", line.c_str());
  }
  void Done() {
    if (enabled_ && tty_) std::fprintf(stderr, "\n");
  }

 private:
  bool enabled_, tty_;
  Clock::time_point start_ = Clock::now(), last_{};
};

// Hash of what determines the settled packing: everything but the discharge, the outputs and
// the names.
std::string FillKey(const HopperScene& scene) {
  HopperScene s = scene;
  s.name = "fill";
  s.description.clear();
  s.source.clear();
  s.discharge = DischargeSpec{};
  s.output = OutputSpec{};
  if (!s.fill.settle_with_cohesion) {  // settled without cohesion: one packing for every k
    s.particle_particle.cohesion_energy_density = 0.0;
    s.particle_wall.cohesion_energy_density = 0.0;
  }
  // The format tag changes whenever the solver's state layout or physics changes, so that no
  // packing from an older build is reused.
  return fmt::format("{:016x}", Fnv1a64("silo packing v1\n" + DescribeScene(s)));
}

std::string SceneKey(const HopperScene& scene) {
  HopperScene s = scene;
  s.source.clear();
  return fmt::format("{:016x}", Fnv1a64(DescribeScene(s)));
}

// Everything a run measures or decides on, so that a checkpoint carries it all.
struct RunState {
  int phase = 0;  // 0: settling, 1: discharging
  bool settled = false;
  double settle_time = 0;
  std::int64_t settle_steps = 0;
  double t_open = 0;
  double initial_mass = 0;
  double removed_before = 0;
  double next_checkpoint = 0;
  std::vector<double> ts, v_out, mass_flow, discharged, left, solid, v_mean, in_zone;
  std::vector<double> profile_sum, profile_n;  // samples x bins
  std::uint64_t next_field = 0;
  double next_snapshot = 0;
  std::uint64_t snapshot_index = 0;
  std::vector<double> pvd_times;
  std::string pvd_files;  // newline-separated
  double wall_time_before = 0;  // of earlier processes of this run [s]
  // Steps of the current settle chunk or sample interval not yet run (a stop between two
  // kStopPollSteps slices leaves some for the resumed run).
  std::int64_t pending_steps = 0;
  // Sum over the steps this run executed of the particles present: the work actually done (a
  // discharging hopper empties, and a reused packing's settle steps were done by another run).
  double particle_steps = 0;
};

// The run's scalar state in a checkpoint, one named section each ("run.phase", ...), written and
// read through this one table so that save and restore cannot drift apart (issue 15). `max` < 0:
// any finite value >= 0; else a whole number in [0, max] (max_key names a limit known only at
// restore: 1 the field count, 2 the steps of one chunk). Checkpoints before the names kept the same
// fields in this order in one array, "run.scalars" (12 to 14 values); they are still read.
struct RunScalarField {
  const char* name;
  const char* meaning;
  double max;
  int max_key;
  double (*get)(const RunState&);
  void (*set)(RunState&, double);
};

constexpr RunScalarField kRunScalarFields[] = {
    {"phase", "phase (0 settling, 1 discharging)", 1, 0, [](const RunState& s) { return double(s.phase); },
     [](RunState& s, double v) { s.phase = int(v); }},
    {"settled", "settled (0 or 1)", 1, 0, [](const RunState& s) { return double(s.settled); },
     [](RunState& s, double v) { s.settled = v != 0; }},
    {"settle_time", "settle time [s]", -1, 0, [](const RunState& s) { return s.settle_time; },
     [](RunState& s, double v) { s.settle_time = v; }},
    {"settle_steps", "settle steps", 9.0e15, 0, [](const RunState& s) { return double(s.settle_steps); },
     [](RunState& s, double v) { s.settle_steps = std::int64_t(v); }},
    {"t_open", "t_open [s]", -1, 0, [](const RunState& s) { return s.t_open; },
     [](RunState& s, double v) { s.t_open = v; }},
    {"initial_mass", "initial mass [kg]", -1, 0, [](const RunState& s) { return s.initial_mass; },
     [](RunState& s, double v) { s.initial_mass = v; }},
    {"removed_before", "mass removed before the opening [kg]", -1, 0,
     [](const RunState& s) { return s.removed_before; }, [](RunState& s, double v) { s.removed_before = v; }},
    {"next_checkpoint", "next checkpoint time [s]", -1, 0, [](const RunState& s) { return s.next_checkpoint; },
     [](RunState& s, double v) { s.next_checkpoint = v; }},
    {"next_field", "next field (index into field_times)", 0, 1, [](const RunState& s) { return double(s.next_field); },
     [](RunState& s, double v) { s.next_field = std::uint64_t(v); }},
    {"next_snapshot", "next snapshot time [s]", -1, 0, [](const RunState& s) { return s.next_snapshot; },
     [](RunState& s, double v) { s.next_snapshot = v; }},
    {"snapshot_index", "snapshot index", 99999, 0, [](const RunState& s) { return double(s.snapshot_index); },
     [](RunState& s, double v) { s.snapshot_index = std::uint64_t(v); }},
    {"wall_time_before", "wall time of earlier processes [s]", -1, 0,
     [](const RunState& s) { return s.wall_time_before; }, [](RunState& s, double v) { s.wall_time_before = v; }},
    {"particle_steps", "particle-steps so far", -1, 0, [](const RunState& s) { return s.particle_steps; },
     [](RunState& s, double v) { s.particle_steps = v; }},
    {"pending_steps", "pending steps", 0, 2, [](const RunState& s) { return double(s.pending_steps); },
     [](RunState& s, double v) { s.pending_steps = std::int64_t(v); }},
};
// Of the old positional array: the first 12 fields were always there, particle_steps and
// pending_steps were added later (absent: 0).
constexpr std::size_t kLegacyRequiredScalars = 12;

class HopperRunner {
 public:
  HopperRunner(const HopperScene& scene, const RunOptions& opts)
      : scene_(scene),
        opts_(opts),
        dir_(opts.out_dir),
        model_(BuildHopper(scene, opts.threads, opts.out_dir + "/last_good_state.csv",
                           BuildLimits{opts.force ? std::numeric_limits<double>::infinity() : kMaxParticleSteps,
                                       opts.stop_requested})),
        sim_(*model_.simulation),
        zone_{0.0, scene.geometry.OutletRadius(), scene.output.zone_height * scene.particles.MeanDiameter(),
              scene.geometry.IsSlot() ? dem::analysis::OutletShape::kSlot : dem::analysis::OutletShape::kDisc,
              scene.geometry.depth},
        counter_(zone_),
        no_flow_(scene.discharge.no_flow_velocity, scene.discharge.no_flow_hold),
        progress_(opts.progress),
        pvd_(opts.out_dir + "/particles.pvd") {
    // A slot's profile spans the whole width (-b/2 to b/2): radial_bins strips per half-width.
    bins_ = scene.geometry.IsSlot() ? 2 * scene.output.radial_bins : scene.output.radial_bins;
    dt_ = sim_.options().time_step;
    particles_ = sim_.particles().size();
    steps_per_sample_ = StepsIn(scene.output.timeseries_interval);
    settle_chunk_ = std::max<std::int64_t>(20, StepsIn(2e-4));
    interval_ = double(steps_per_sample_) * dt_;
    field_times_ = scene.output.field_times;
    std::sort(field_times_.begin(), field_times_.end());
    packing_dir_ = opts.packing_cache.empty()
                       ? (fs::path(dir_).parent_path() / "packings").string()
                       : opts.packing_cache;
    if (fs::path(dir_).parent_path().empty() && opts.packing_cache.empty()) packing_dir_ = "packings";
  }

  RunSummary Run() {
    const auto start = Clock::now();
    if (opts_.resume) Resume();
    else if (!RestorePacking()) {
      state_.next_checkpoint = scene_.output.checkpoint_interval;
    }
    SetCohesion(state_.phase == 1 || scene_.fill.settle_with_cohesion);
    WriteHopperVtp(dir_ + "/hopper.vtp", scene_, model_.wall_top);
    bool stopped = false;
    if (state_.phase == 0) stopped = !Settle(start);
    if (!stopped && state_.phase == 0) OpenOutlet();
    if (!stopped) stopped = !Discharge(start);
    progress_.Done();
    WriteTimeseries();
    const double wall = state_.wall_time_before + std::chrono::duration<double>(Clock::now() - start).count();
    if (stopped) {
      state_.wall_time_before = wall;
      WriteCheckpoint();
      summary_.completed = false;
      summary_.end_reason = "stopped by signal; resume with --resume";
    }
    Finish(wall);
    return summary_;
  }

 private:
  bool StopRequested() const { return opts_.stop_requested && opts_.stop_requested->load(); }
  double Rate(Clock::time_point start) const {
    const double s = std::chrono::duration<double>(Clock::now() - start).count();
    return s > 0 ? (state_.particle_steps - particle_steps_at_start_) / s : 0.0;
  }
  // Whole steps of dt in `duration` (at least 1), rounded; bounded before the conversion (the
  // scene's bounds and the cost limit keep real values far below).
  std::int64_t StepsIn(double duration) const {
    const double steps = std::round(duration / dt_);
    if (!(steps <= 1e15))
      throw InvalidParameters(fmt::format("{}: {:.4g} s is {:.4g} steps of dt = {:.4g} s: more than 1e15",
                                          scene_.source, duration, steps, dt_));
    return std::max<std::int64_t>(1, static_cast<std::int64_t>(steps));
  }
  void Advance(std::int64_t steps) {
    state_.particle_steps += double(sim_.particles().size()) * double(steps);
    sim_.Step(steps);
  }
  // Runs state_.pending_steps in slices of kStopPollSteps, reading the stop flag before each;
  // returns false when stopped (what is left stays in pending_steps, saved in the checkpoint).
  // Step(a) then Step(b) is bit for bit Step(a + b), so slicing changes no result.
  bool RunPending() {
    while (state_.pending_steps > 0) {
      if (StopRequested()) return false;
      const std::int64_t n = std::min(state_.pending_steps, kStopPollSteps);
      Advance(n);
      state_.pending_steps -= n;
    }
    return true;
  }

  // --- checkpoints -----------------------------------------------------------------------
  void SaveRunState(CheckpointFile& f) const {
    const RunState& s = state_;
    f.PutString("run.scene_key", SceneKey(scene_));
    for (const RunScalarField& field : kRunScalarFields) f.PutDouble(std::string("run.") + field.name, field.get(s));
    f.PutDoubles("run.ts", s.ts);
    f.PutDoubles("run.v_out", s.v_out);
    f.PutDoubles("run.mass_flow", s.mass_flow);
    f.PutDoubles("run.discharged", s.discharged);
    f.PutDoubles("run.left", s.left);
    f.PutDoubles("run.solid", s.solid);
    f.PutDoubles("run.v_mean", s.v_mean);
    f.PutDoubles("run.in_zone", s.in_zone);
    f.PutDoubles("run.profile_sum", s.profile_sum);
    f.PutDoubles("run.profile_n", s.profile_n);
    f.PutDoubles("run.pvd_times", s.pvd_times);
    f.PutString("run.pvd_files", s.pvd_files);
    f.PutU32("run.crossed", counter_.CrossedIds());
    f.PutU32("run.above", counter_.AboveIds());
    f.PutDouble("run.crossed_mass", counter_.total_mass());
    const auto below = no_flow_.below_since();
    f.PutDoubles("run.no_flow", std::vector<double>{below ? 1.0 : 0.0, below.value_or(0.0),
                                                    no_flow_.arched() ? 1.0 : 0.0});
  }

  void WriteCheckpoint() {
    CheckpointFile f;
    sim_.SaveState(f);
    SaveRunState(f);
    f.Write(dir_ + "/checkpoint.bin");
  }

  void Resume() {
    const std::string path = dir_ + "/checkpoint.bin";
    if (!fs::exists(path)) throw Error("--resume: no checkpoint at " + path);
    const CheckpointFile f = CheckpointFile::Read(path);
    if (f.String("run.scene_key") != SceneKey(scene_))
      throw Error("--resume: " + path + " was written for another scene (the scene file changed)");
    sim_.RestoreState(f);
    RunState s;  // checked in full before it replaces state_
    auto check = [&](bool ok, const std::string& section, const std::string& rule) {
      if (!ok) throw CheckpointError(path, section, ": " + rule);
    };
    // Named sections, or the positional array of older checkpoints (the same fields in table order).
    const bool named = !f.Has("run.scalars");
    std::vector<double> legacy;
    if (!named) {
      legacy = f.Doubles("run.scalars");
      check(legacy.size() >= kLegacyRequiredScalars && legacy.size() <= std::size(kRunScalarFields), "run.scalars",
            fmt::format("{} values: must be {} to {}", legacy.size(), kLegacyRequiredScalars,
                        std::size(kRunScalarFields)));
    }
    const double limits[] = {0, double(field_times_.size()), double(std::max(steps_per_sample_, settle_chunk_))};
    for (std::size_t i = 0; i < std::size(kRunScalarFields); ++i) {
      const RunScalarField& field = kRunScalarFields[i];
      const std::string section = named ? std::string("run.") + field.name : "run.scalars";
      if (named) check(f.Has(section) && f.Doubles(section).size() == 1, section, "missing, or not one number");
      const double v = named ? f.Double(section) : (i < legacy.size() ? legacy[i] : 0.0);
      check(std::isfinite(v) && v >= 0, section, fmt::format("{} = {}: must be finite and >= 0", field.meaning, v));
      const double max = field.max_key > 0 ? limits[field.max_key] : field.max;
      if (max >= 0)
        check(v == std::floor(v) && v <= max, section,
              fmt::format("{} = {}: must be a whole number <= {}", field.meaning, v, max));
      field.set(s, v);
    }
    check(s.t_open <= sim_.time(), named ? "run.t_open" : "run.scalars",
          fmt::format("t_open = {}: must be <= the time {}", s.t_open, sim_.time()));
    s.ts = f.Doubles("run.ts");
    s.v_out = f.Doubles("run.v_out");
    s.mass_flow = f.Doubles("run.mass_flow");
    s.discharged = f.Doubles("run.discharged");
    s.left = f.Doubles("run.left");
    s.solid = f.Doubles("run.solid");
    s.v_mean = f.Doubles("run.v_mean");
    s.in_zone = f.Doubles("run.in_zone");
    s.profile_sum = f.Doubles("run.profile_sum");
    s.profile_n = f.Doubles("run.profile_n");
    s.pvd_times = f.Doubles("run.pvd_times");
    s.pvd_files = f.String("run.pvd_files");
    check(s.phase == 1 || s.ts.empty(), "run.ts", fmt::format("{} samples while settling: must be none", s.ts.size()));
    const std::pair<const char*, const std::vector<double>*> columns[] = {
        {"run.ts", &s.ts},         {"run.v_out", &s.v_out}, {"run.mass_flow", &s.mass_flow},
        {"run.discharged", &s.discharged}, {"run.left", &s.left},   {"run.solid", &s.solid},
        {"run.v_mean", &s.v_mean}, {"run.in_zone", &s.in_zone}, {"run.profile_sum", &s.profile_sum},
        {"run.profile_n", &s.profile_n}, {"run.pvd_times", &s.pvd_times}};
    for (const auto& [name, values] : columns) {
      const std::size_t expected = std::string_view(name).starts_with("run.profile") ? s.ts.size() * std::size_t(bins_)
                                   : std::string_view(name) == "run.pvd_times"   ? values->size()
                                                                                 : s.ts.size();
      check(values->size() == expected, name,
            fmt::format("{} values: must be {} (as many as run.ts{})", values->size(), expected,
                        std::string_view(name).starts_with("run.profile") ? " x radial bins" : ""));
      for (std::size_t i = 0; i < values->size(); ++i)
        check(std::isfinite((*values)[i]), name, fmt::format("[{}] = {}: must be finite", i, (*values)[i]));
    }
    for (std::size_t i = 1; i < s.ts.size(); ++i)
      check(s.ts[i] >= s.ts[i - 1], "run.ts", fmt::format("[{}] = {} < [{}]: times must not decrease", i, s.ts[i], i - 1));
    check(std::size_t(std::count(s.pvd_files.begin(), s.pvd_files.end(), '\n')) == s.pvd_times.size(), "run.pvd_files",
          fmt::format("must name one file per line for the {} times of run.pvd_times", s.pvd_times.size()));
    check(s.pvd_files.find('/') == std::string::npos, "run.pvd_files", "file names must not contain '/'");
    const auto crossed = f.U32("run.crossed"), above = f.U32("run.above");
    const std::uint32_t next_id = sim_.particles().next_id;
    for (const auto* ids : {&crossed, &above})
      for (std::size_t i = 0; i < ids->size(); ++i)
        check((*ids)[i] < next_id, ids == &crossed ? "run.crossed" : "run.above",
              fmt::format("[{}] = {}: must be < the next particle id {}", i, (*ids)[i], next_id));
    const double crossed_mass = f.Double("run.crossed_mass");
    check(std::isfinite(crossed_mass) && crossed_mass >= 0, "run.crossed_mass",
          fmt::format("{}: must be finite and >= 0", crossed_mass));
    const auto nf = f.Doubles("run.no_flow");
    check(nf.size() == 3, "run.no_flow", fmt::format("{} values: must be 3", nf.size()));
    check((nf[0] == 0 || nf[0] == 1) && (nf[2] == 0 || nf[2] == 1) && std::isfinite(nf[1]), "run.no_flow",
          fmt::format("({}, {}, {}): flags must be 0 or 1, the time finite", nf[0], nf[1], nf[2]));
    counter_.Restore(crossed, above, crossed_mass);
    no_flow_.Restore(nf[0] != 0 ? std::optional<double>(nf[1]) : std::nullopt, nf[2] != 0);
    state_ = std::move(s);
    std::size_t pos = 0;
    for (double t : state_.pvd_times) {
      const std::size_t end = state_.pvd_files.find('\n', pos);
      pvd_.Add(t, state_.pvd_files.substr(pos, end - pos));
      pos = end + 1;
    }
    particle_steps_at_start_ = state_.particle_steps;
  }

  // The settled packing of an identical fill, saved by an earlier run.
  bool RestorePacking() {
    const std::string path = packing_dir_ + "/" + FillKey(scene_) + ".packing";
    if (!fs::exists(path)) return false;
    const CheckpointFile f = CheckpointFile::Read(path);
    sim_.RestoreState(f);
    const auto v = f.Doubles("packing.scalars");
    if (!(v.size() == 3 && (v[0] == 0 || v[0] == 1) && std::isfinite(v[1]) && v[1] >= 0 && v[2] >= 0 &&
          v[2] <= 9e15 && v[2] == std::floor(v[2])))
      throw CheckpointError(path, "packing.scalars",
                            ": must be 3 values: settled (0 or 1), settle time (finite, >= 0), settle steps "
                            "(a whole number >= 0)");
    state_.settled = v[0] != 0;
    state_.settle_time = v[1];
    state_.settle_steps = std::int64_t(v[2]);
    state_.phase = 0;
    state_.next_checkpoint = sim_.time() + scene_.output.checkpoint_interval;
    packing_reused_ = true;
    particle_steps_at_start_ = state_.particle_steps;
    return true;
  }

  void SavePacking() const {
    CheckpointFile f;
    sim_.SaveState(f);
    f.PutDoubles("packing.scalars",
                 std::vector<double>{state_.settled ? 1.0 : 0.0, state_.settle_time, double(state_.settle_steps)});
    f.Write(packing_dir_ + "/" + FillKey(scene_) + ".packing");
  }

  void MaybeCheckpoint() {
    if (scene_.output.checkpoint_interval <= 0) return;
    if (sim_.time() + 1e-12 < state_.next_checkpoint) return;
    state_.next_checkpoint = NextMultipleAfter(sim_.time() + 1e-12, scene_.output.checkpoint_interval);
    WriteCheckpoint();
  }
  // The first multiple of `interval` after t, computed directly (a loop of += never advances when
  // the interval is below t's resolution), and always > t.
  static double NextMultipleAfter(double t, double interval) {
    const double next = (std::floor(t / interval) + 1.0) * interval;
    return next > t ? next : std::nextafter(t, std::numeric_limits<double>::infinity());
  }

  // --- phases ----------------------------------------------------------------------------
  // Returns false if stopped by a signal.
  bool Settle(Clock::time_point start) {
    if (packing_reused_) {
      state_.phase = 0;
      return true;
    }
    // Particles are inserted at rest: the kinetic-energy criterion only means "settled" once
    // they have had time to fall through the insertion region (twice the free-fall time).
    const double min_settle_time =
        scene_.fill.min_settle_fall_times * std::sqrt(2.0 * model_.insertion_top / kStandardGravity);
    const double limit = std::max(scene_.fill.max_settle_time, min_settle_time);
    while (true) {
      if (state_.pending_steps == 0) {  // a resumed chunk goes on where it stopped
        if (!(sim_.time() < limit)) break;
        if (StopRequested()) return false;
        state_.pending_steps = settle_chunk_;
      }
      if (!RunPending()) return false;
      const double ke = sim_.particles().KineticEnergy() / double(std::max<std::size_t>(1, sim_.particles().size()));
      progress_.Report("settle", sim_.time(), limit, 0.0, Rate(start));
      if (ke < scene_.fill.settle_kinetic_energy && sim_.time() >= min_settle_time) {
        state_.settled = true;
        break;
      }
      MaybeCheckpoint();
    }
    state_.settle_time = sim_.time();
    state_.settle_steps = sim_.step();
    SavePacking();
    return true;
  }

  // The scene's particle-particle and particle-wall pairs, with or without their cohesion.
  void SetCohesion(bool on) {
    const auto particle = static_cast<std::uint16_t>(scene_.MaterialIndex(scene_.particles.material));
    const auto wall = static_cast<std::uint16_t>(scene_.MaterialIndex(scene_.wall_material));
    dem::PairProperties pp = scene_.particle_particle, pw = scene_.particle_wall;
    if (!on) pp.cohesion_energy_density = pw.cohesion_energy_density = 0.0;
    sim_.SetPairProperties(particle, particle, pp);
    if (wall != particle) sim_.SetPairProperties(particle, wall, pw);
  }

  void OpenOutlet() {
    SetCohesion(true);
    sim_.walls().OpenOutlet(model_.plug);
    state_.phase = 1;
    state_.t_open = sim_.time();
    state_.initial_mass = sim_.particles().TotalMass();
    state_.removed_before = sim_.statistics().removed_mass;
    counter_.Update(View(sim_.particles()));
  }

  std::string EndCondition(double t) {
    const auto& d = scene_.discharge;
    if (t >= d.max_time - 0.5 * interval_) return "max_time reached";
    if (sim_.particles().empty()) return "hopper empty";
    if (d.end == DischargeEnd::kEmpty && double(sim_.particles().size()) < d.empty_fraction * double(particles_))
      return "hopper empty (below empty_fraction)";
    if (no_flow_.arched() && d.end != DischargeEnd::kTime)
      return fmt::format("arched at t = {:.4g} s (no flow for {} s)", no_flow_.arched_at(), d.no_flow_hold);
    if (d.end == DischargeEnd::kStationary && state_.ts.size() > 20) {
      dem::analysis::StationaryWindowOptions w;
      w.min_duration = d.stationary_duration;
      const auto window = dem::analysis::DetectStationaryWindow(state_.ts, state_.v_out, w);
      if (window.found && window.last + 3 >= state_.ts.size()) return "stationary flow reached";
    }
    return "";
  }

  void WriteOutputsAt(double t) {
    if (scene_.output.snapshot_interval > 0 && t >= state_.next_snapshot - 1e-12) {
      WriteSnapshot(t);
      state_.next_snapshot += scene_.output.snapshot_interval;
      if (!(state_.next_snapshot > t - 1e-12))  // an interval below t's resolution: the next multiple
        state_.next_snapshot = NextMultipleAfter(t, scene_.output.snapshot_interval);
    }
    while (state_.next_field < field_times_.size() &&
           t >= field_times_[state_.next_field] - 0.5 * interval_) {
      const double d = scene_.particles.MeanDiameter();
      const std::string path = dir_ + fmt::format("/fields_t{:.4f}.csv", field_times_[state_.next_field]);
      if (scene_.geometry.IsSlot()) {
        WritePlaneFields(path);
        ++state_.next_field;
        continue;
      }
      dem::analysis::AxisymmetricGrid grid;
      grid.r_max = scene_.geometry.TopRadius();
      grid.width = scene_.output.field_width * d;
      grid.r_bins = GridBins(grid.r_max, 0.5 * d);
      grid.z_min = 0.0;
      grid.z_max = std::max(model_.wall_top, 4 * grid.width);
      grid.z_bins = GridBins(grid.z_max, 0.5 * d);
      dem::analysis::CoarseGrain(View(sim_.particles()), grid).WriteCsv(path);
      ++state_.next_field;
    }
  }

  // x-z fields of a slot over its whole width, uniform over the periodic depth.
  void WritePlaneFields(const std::string& path) const {
    const double d = scene_.particles.MeanDiameter();
    dem::analysis::PlaneGrid grid;
    grid.x_max = scene_.geometry.TopRadius();
    grid.x_min = -grid.x_max;
    grid.width = scene_.output.field_width * d;
    grid.x_bins = GridBins(grid.x_max - grid.x_min, 0.5 * d);
    grid.z_min = 0.0;
    grid.z_max = std::max(model_.wall_top, 4 * grid.width);
    grid.z_bins = GridBins(grid.z_max, 0.5 * d);
    grid.depth = scene_.geometry.depth;
    dem::analysis::CoarseGrainPlane(View(sim_.particles()), grid).WriteCsv(path);
  }

  void WriteSnapshot(double t) {
    const std::string name = fmt::format("particles_{:05d}.vtu", state_.snapshot_index++);
    const dem::Particles& p = sim_.particles();
    ParticleView view = View(p);
    std::vector<std::uint32_t> contacts(p.size(), 0);
    std::vector<std::int64_t> index_of(p.next_id + 1, -1);
    for (std::size_t i = 0; i < p.size(); ++i) index_of[p.id[i]] = std::int64_t(i);
    for (const auto& c : sim_.TouchingContacts())
      for (std::uint32_t id : c)
        if (id < index_of.size() && index_of[id] >= 0) ++contacts[std::size_t(index_of[id])];
    view.contacts = contacts;
    dem::analysis::WriteParticlesVtu(dir_ + "/" + name, view);
    pvd_.Add(t, name);
    state_.pvd_times.push_back(t);
    state_.pvd_files += name + "\n";
  }

  void Sample() {
    RunState& s = state_;
    const double t = sim_.time() - s.t_open;
    const ParticleView view = View(sim_.particles());
    const auto sample = dem::analysis::MeasureOutletZone(view, zone_);
    const double crossed = counter_.Update(view);
    const auto [sum, count] = scene_.geometry.IsSlot() ? dem::analysis::SampleSlotProfile(view, zone_, bins_)
                                                       : dem::analysis::SampleRadialProfile(view, zone_, bins_);
    s.profile_sum.insert(s.profile_sum.end(), sum.begin(), sum.end());
    s.profile_n.insert(s.profile_n.end(), count.begin(), count.end());
    const double vm = MeanAxialVelocity(sim_.particles());
    // The paper's no-flow criterion is about a hopper that still holds its bulk: a few cohesive
    // particles left stuck on the wall of an emptied hopper are not an arch.
    if (double(sim_.particles().size()) >= scene_.discharge.empty_fraction * double(particles_))
      no_flow_.Update(t, vm);
    s.ts.push_back(t);
    s.v_out.push_back(sample.v_outlet);
    s.mass_flow.push_back(crossed / interval_);
    s.discharged.push_back(counter_.total_mass());
    s.left.push_back(double(sim_.particles().size()));
    s.solid.push_back(sample.solid_fraction);
    s.v_mean.push_back(vm);
    s.in_zone.push_back(double(sample.particles_in_zone));
  }

  bool Discharge(Clock::time_point start) {
    while (true) {
      if (state_.pending_steps == 0) {  // a resumed sample interval goes on where it stopped
        const double t = sim_.time() - state_.t_open;
        WriteOutputsAt(t);
        const std::string end = EndCondition(t);
        if (!end.empty()) {
          summary_.end_reason = end;
          summary_.completed = true;
          return true;
        }
        if (StopRequested()) return false;
        state_.pending_steps = steps_per_sample_;
      }
      if (!RunPending()) return false;
      Sample();
      if (state_.ts.size() % 50 == 0) WriteTimeseries();
      progress_.Report("discharge", sim_.time() - state_.t_open, scene_.discharge.max_time, counter_.total_mass(),
                       Rate(start));
      MaybeCheckpoint();
    }
  }

  void WriteTimeseries() const {
    const RunState& s = state_;
    CsvWriter csv({"t", "v_outlet", "mass_flow", "discharged_mass", "particles_left", "outlet_solid_fraction",
                   "v_mean_axial", "particles_in_zone"});
    for (std::size_t i = 0; i < s.ts.size(); ++i)
      csv.AddRow({s.ts[i], s.v_out[i], s.mass_flow[i], s.discharged[i], s.left[i], s.solid[i], s.v_mean[i],
                  s.in_zone[i]});
    csv.Write(dir_ + "/timeseries.csv");
  }

  // --- results ---------------------------------------------------------------------------
  void Finish(double wall) {
    const RunState& s = state_;
    RunSummary& out = summary_;
    out.arched = no_flow_.arched();
    out.arched_at = no_flow_.arched_at();
    out.particles = particles_;
    // A steady value needs a steady stretch: at least 10 samples and a fifth of the discharge
    // (bursty cohesive flows otherwise yield a window of a few samples at the very end).
    dem::analysis::StationaryWindowOptions wopt;
    wopt.min_duration = s.ts.empty() ? 0.0 : std::max(10.0 * interval_, 0.2 * s.ts.back());
    const auto window = dem::analysis::DetectStationaryWindow(s.ts, s.v_out, wopt);
    out.stationary_found = window.found && !out.arched;
    const bool slot = scene_.geometry.IsSlot();
    CsvWriter profile = slot ? CsvWriter({"x", "x_over_half_width", "v_axial", "samples"})
                             : CsvWriter({"r", "v_axial", "samples"});
    if (out.stationary_found) {
      out.stationary_start = window.t_start;
      out.stationary_end = window.t_end;
      double mf = 0, sf = 0;
      for (std::size_t i = window.first; i <= window.last; ++i) {
        mf += s.mass_flow[i];
        sf += s.solid[i];
      }
      const double n = double(window.last - window.first + 1);
      out.v_outlet_steady = window.mean;
      out.mass_flow_steady = mf / n;
      out.outlet_porosity = 1.0 - sf / n;
      const double v76 = std::tanh(1.0) * window.mean;
      for (std::size_t i = 0; i < s.ts.size(); ++i)
        if (s.v_out[i] >= v76) {
          const double v0 = i > 0 ? s.v_out[i - 1] : 0.0, t0 = i > 0 ? s.ts[i - 1] : 0.0;
          out.t76_measured = t0 + (s.ts[i] - t0) * (v76 - v0) / (s.v_out[i] - v0);
          break;
        }
      for (int k = 0; k < bins_; ++k) {
        double sum = 0, count = 0;
        for (std::size_t i = window.first; i <= window.last; ++i) {
          sum += s.profile_sum[i * bins_ + k];
          count += s.profile_n[i * bins_ + k];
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
    out.steps = sim_.step();
    out.discharged_mass = counter_.total_mass();
    out.initial_mass = s.initial_mass;
    out.remaining_mass = sim_.particles().TotalMass();
    out.wall_time_s = wall;
    out.particle_steps = s.particle_steps;
    out.particle_steps_per_second = wall > 0 ? s.particle_steps / wall : 0.0;

    RunRecord r = RecordOfRun(scene_, out, sim_.time_step_report(), model_.wall_top, zone_.height);
    r.stationary_reason = out.arched ? "arched" : window.reason;
    r.settle_steps = s.settle_steps;
    r.settled = s.settled;
    r.settle_time = s.settle_time;
    r.packing_reused = packing_reused_;
    r.threads = opts_.threads;
    r.removed_mass = sim_.statistics().removed_mass - s.removed_before;
    WriteRunRecord(r, dir_ + "/summary.json");
  }

  const HopperScene& scene_;
  RunOptions opts_;
  std::string dir_;
  HopperModel model_;
  dem::Simulation& sim_;
  dem::analysis::OutletZone zone_;
  dem::analysis::OutletCrossingCounter counter_;
  dem::analysis::NoFlowDetector no_flow_;
  Progress progress_;
  dem::analysis::PvdSeries pvd_;
  RunState state_;
  RunSummary summary_;
  std::string packing_dir_;
  bool packing_reused_ = false;
  int bins_ = 10;
  double dt_ = 0, interval_ = 0;
  std::size_t particles_ = 0;
  std::int64_t steps_per_sample_ = 1;
  std::int64_t settle_chunk_ = 20;
  double particle_steps_at_start_ = 0;
  std::vector<double> field_times_;
};

}  // namespace

RunSummary RunHopper(const HopperScene& scene, const RunOptions& options) {
  fs::create_directories(options.out_dir);
  HopperRunner runner(scene, options);
  return runner.Run();
}

}  // namespace silo::hopper
