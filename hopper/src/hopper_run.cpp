#include "silo/hopper/hopper_run.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "run_checkpoint.hpp"
#include "silo/core/checkpoint_file.hpp"
#include "silo/core/constants.hpp"
#include "silo/core/error.hpp"
#include "silo/hopper/discharge_measurement.hpp"
#include "silo/hopper/hopper_builder.hpp"
#include "silo/hopper/run_record.hpp"
#include "silo/hopper/scene_io.hpp"

namespace silo::hopper {

namespace {

namespace fs = std::filesystem;
using analysis::ParticleView;
using Clock = std::chrono::steady_clock;

ParticleView View(const dem::Particles& p) { return analysis::ViewOfArrays(p); }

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
    const std::string line = fmt::format(
        "{:<9} [{}{}] t = {:.4f} s, discharged {:.4g} kg, {:.3g} particle-steps/s, ETA {:.0f} s",
        phase, std::string(filled, '#'), std::string(width - filled, '.'), t, discharged, rate,
        eta);
    if (tty_)
      std::fprintf(stderr, "\r%s   ", line.c_str());
    else
      std::fprintf(stderr, "%s\n", line.c_str());
  }
  void Done() {
    if (enabled_ && tty_) std::fprintf(stderr, "\n");
  }

 private:
  bool enabled_, tty_;
  Clock::time_point start_ = Clock::now(), last_{};
};

// One run, as the procedure it implements: restore (a checkpoint or a cached packing), settle,
// open, discharge sample by sample, finish. Measuring is DischargeMeasurement's, the checkpoint
// format run_checkpoint's; this class only orders the steps and advances the solver.
class HopperRunner {
 public:
  HopperRunner(const HopperScene& scene, const RunOptions& opts)
      : scene_(scene),
        opts_(opts),
        dir_(opts.out_dir),
        model_(BuildHopper(
            scene, opts.threads, opts.out_dir + "/last_good_state.csv",
            BuildLimits{opts.force ? std::numeric_limits<double>::infinity() : kMaxParticleSteps,
                        opts.stop_requested})),
        sim_(*model_.simulation),
        dt_(sim_.options().time_step),
        particles_(sim_.particles().size()),
        steps_per_sample_(StepsIn(scene.output.timeseries_interval)),
        settle_chunk_(std::max<std::int64_t>(20, StepsIn(2e-4))),
        interval_(double(steps_per_sample_) * dt_),
        measurement_(scene, particles_, interval_, dir_),
        progress_(opts.progress) {
    packing_dir_ = opts.packing_cache.empty() ? (fs::path(dir_).parent_path() / "packings").string()
                                              : opts.packing_cache;
    if (fs::path(dir_).parent_path().empty() && opts.packing_cache.empty())
      packing_dir_ = "packings";
  }

  RunSummary Run() {
    start_ = Clock::now();
    if (opts_.resume)
      Resume();
    else if (!RestorePacking()) {
      state_.next_checkpoint = scene_.output.checkpoint_interval;
    }
    SetCohesion(state_.phase == 1 || scene_.fill.settle_with_cohesion);
    WriteHopperVtp(dir_ + "/hopper.vtp", scene_, model_.wall_top);
    bool stopped = false;
    if (state_.phase == 0) stopped = !Settle();
    if (!stopped && state_.phase == 0) OpenOutlet();
    if (!stopped) stopped = !Discharge();
    progress_.Done();
    measurement_.WriteTimeseries();
    const double wall = WallTime();
    if (stopped) {
      WriteCheckpoint();
      summary_.completed = false;
      summary_.end_reason = "stopped by signal; resume with --resume";
    }
    Finish(wall);
    return summary_;
  }

 private:
  bool StopRequested() const { return opts_.stop_requested && opts_.stop_requested->load(); }
  double Rate() const {  // this process's particle-steps per second
    const double s = std::chrono::duration<double>(Clock::now() - start_).count();
    return s > 0 ? (state_.particle_steps - particle_steps_at_start_) / s : 0.0;
  }
  // Whole steps of dt in `duration` (at least 1), rounded; bounded before the conversion (the
  // scene's bounds and the cost limit keep real values far below).
  std::int64_t StepsIn(double duration) const {
    const double steps = std::round(duration / dt_);
    if (!(steps <= 1e15))
      throw InvalidParameters(
          fmt::format("{}: {:.4g} s is {:.4g} steps of dt = {:.4g} s: more than 1e15",
                      scene_.source, duration, steps, dt_));
    return std::max<std::int64_t>(1, static_cast<std::int64_t>(steps));
  }
  void Advance(std::int64_t steps) {
    state_.particle_steps += double(sim_.particles().size()) * double(steps);
    // The adapter's counters count from this process's start; the run adds what each call adds.
    const dem::SimulationStatistics& stats = sim_.statistics();
    const std::int64_t switches = stats.thread_switches, one_thread = stats.one_thread_steps;
    sim_.Step(steps);
    state_.thread_switches += stats.thread_switches - switches;
    state_.one_thread_steps += stats.one_thread_steps - one_thread;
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

  // --- checkpoints and the packing cache -----------------------------------------------
  // The run's wall time so far: its earlier processes' and this one's since Run() began.
  double WallTime() const {
    return state_.wall_time_before + std::chrono::duration<double>(Clock::now() - start_).count();
  }
  void WriteCheckpoint() {
    CheckpointFile f;
    sim_.SaveState(f);
    // The wall time up to this checkpoint, which a resumed process continues from. Saving only
    // the earlier processes' time (as before) lost a crashed process's time up to its last
    // checkpoint, while its particle-steps were kept: the resumed run's rate came out too high.
    RunState saved = state_;
    saved.wall_time_before = WallTime();
    SaveRunState(f, scene_, saved, measurement_);
    f.Write(dir_ + "/checkpoint.bin");
  }

  void Resume() {
    const std::string path = dir_ + "/checkpoint.bin";
    if (!fs::exists(path)) throw Error("--resume: no checkpoint at " + path);
    const CheckpointFile f = CheckpointFile::Read(path);
    CheckCheckpointScene(f, path, scene_);
    sim_.RestoreState(f);
    RunCheckpointLimits limits;
    limits.field_count = scene_.output.field_times.size();
    limits.max_pending_steps = std::max(steps_per_sample_, settle_chunk_);
    limits.profile_bins = measurement_.profile_bins();
    limits.next_particle_id = sim_.particles().next_id;
    limits.time = sim_.time();
    RestoredRun r = ReadRunState(f, path, limits);  // checked in full before anything is replaced
    measurement_.Restore(std::move(r.series), r.crossed, r.above, r.crossed_mass, r.below_since,
                         r.arched, r.state.outputs);
    state_ = std::move(r.state);
    particle_steps_at_start_ = state_.particle_steps;
  }

  std::string PackingPath() const { return packing_dir_ + "/" + FillKey(scene_) + ".packing"; }

  // The settled packing of an identical fill, saved by an earlier run.
  bool RestorePacking() {
    const std::string path = PackingPath();
    if (!fs::exists(path)) return false;
    const CheckpointFile f = CheckpointFile::Read(path);
    sim_.RestoreState(f);
    const PackingState packing = ReadPackingState(f, path);
    state_.settled = packing.settled;
    state_.settle_time = packing.settle_time;
    state_.settle_steps = packing.settle_steps;
    state_.phase = 0;
    state_.next_checkpoint = sim_.time() + scene_.output.checkpoint_interval;
    packing_reused_ = true;
    particle_steps_at_start_ = state_.particle_steps;
    return true;
  }

  void SavePacking() const {
    CheckpointFile f;
    sim_.SaveState(f);
    SavePackingState(f, {state_.settled, state_.settle_time, state_.settle_steps});
    f.Write(PackingPath());
  }

  void MaybeCheckpoint() {
    if (scene_.output.checkpoint_interval <= 0) return;
    if (sim_.time() + 1e-12 < state_.next_checkpoint) return;
    state_.next_checkpoint =
        NextMultipleAfter(sim_.time() + 1e-12, scene_.output.checkpoint_interval);
    WriteCheckpoint();
  }

  // --- phases ----------------------------------------------------------------------------
  // Returns false if stopped by a signal.
  bool Settle() {
    if (packing_reused_) {
      state_.phase = 0;
      return true;
    }
    // Particles are inserted at rest: the kinetic-energy criterion only means "settled" once
    // they have had time to fall through the insertion region (twice the free-fall time).
    const double min_settle_time = scene_.fill.min_settle_fall_times *
                                   std::sqrt(2.0 * model_.insertion_top / kStandardGravity);
    const double limit = std::max(scene_.fill.max_settle_time, min_settle_time);
    while (true) {
      if (state_.pending_steps == 0) {  // a resumed chunk goes on where it stopped
        if (!(sim_.time() < limit)) break;
        if (StopRequested()) return false;
        state_.pending_steps = settle_chunk_;
      }
      if (!RunPending()) return false;
      const double ke = sim_.particles().KineticEnergy() /
                        double(std::max<std::size_t>(1, sim_.particles().size()));
      progress_.Report("settle", sim_.time(), limit, 0.0, Rate());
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
    const auto particle =
        static_cast<std::uint16_t>(scene_.MaterialIndex(scene_.particles.material));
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
    measurement_.Open(View(sim_.particles()));
  }

  // Each particle's number of touching contacts (for the VTK snapshots).
  std::vector<std::uint32_t> ContactsPerParticle() const {
    const dem::Particles& p = sim_.particles();
    std::vector<std::uint32_t> contacts(p.size(), 0);
    std::vector<std::int64_t> index_of(p.next_id + 1, -1);
    for (std::size_t i = 0; i < p.size(); ++i) index_of[p.id[i]] = std::int64_t(i);
    for (const auto& c : sim_.TouchingContacts())
      for (std::uint32_t id : c)
        if (id < index_of.size() && index_of[id] >= 0) ++contacts[std::size_t(index_of[id])];
    return contacts;
  }

  bool Discharge() {
    while (true) {
      if (state_.pending_steps == 0) {  // a resumed sample interval goes on where it stopped
        const double t = sim_.time() - state_.t_open;
        measurement_.WriteOutputsAt(t, View(sim_.particles()), model_.wall_top, state_.outputs,
                                    [this] { return ContactsPerParticle(); });
        const std::string end = measurement_.EndCondition(t, sim_.particles().size());
        if (!end.empty()) {
          summary_.end_reason = end;
          summary_.completed = true;
          return true;
        }
        if (StopRequested()) return false;
        state_.pending_steps = steps_per_sample_;
      }
      if (!RunPending()) return false;
      measurement_.Sample(sim_.time() - state_.t_open, View(sim_.particles()));
      if (measurement_.series().size() % 50 == 0) measurement_.WriteTimeseries();
      progress_.Report("discharge", sim_.time() - state_.t_open, scene_.discharge.max_time,
                       measurement_.discharged_mass(), Rate());
      MaybeCheckpoint();
    }
  }

  // --- results ---------------------------------------------------------------------------
  void Finish(double wall) {
    RunSummary& out = summary_;
    out.particles = particles_;
    const std::string stationary_reason = measurement_.Finish(out);
    out.steps = sim_.step();
    out.packing_reused = packing_reused_;
    out.initial_mass = state_.initial_mass;
    out.remaining_mass = sim_.particles().TotalMass();
    out.wall_time_s = wall;
    out.particle_steps = state_.particle_steps;
    out.particle_steps_per_second = wall > 0 ? state_.particle_steps / wall : 0.0;
    out.thread_switches = state_.thread_switches;
    out.one_thread_steps = state_.one_thread_steps;

    RunRecord r = RecordOfRun(scene_, out, sim_.time_step_report(), model_.wall_top,
                              measurement_.zone().height);
    r.stationary_reason = stationary_reason;
    r.settle_steps = state_.settle_steps;
    r.settled = state_.settled;
    r.settle_time = state_.settle_time;
    r.packing_reused = packing_reused_;
    r.threads = opts_.threads;
    r.removed_mass = sim_.statistics().removed_mass - state_.removed_before;
    WriteRunRecord(r, dir_ + "/summary.json");
  }

  const HopperScene& scene_;
  RunOptions opts_;
  std::string dir_;
  HopperModel model_;
  dem::Simulation& sim_;
  double dt_;
  std::size_t particles_;
  std::int64_t steps_per_sample_;
  std::int64_t settle_chunk_;
  double interval_;
  DischargeMeasurement measurement_;
  Progress progress_;
  RunState state_;
  RunSummary summary_;
  std::string packing_dir_;
  bool packing_reused_ = false;
  Clock::time_point start_{};  // when this process's Run() began
  double particle_steps_at_start_ = 0;
};

}  // namespace

RunSummary RunHopper(const HopperScene& scene, const RunOptions& options) {
  fs::create_directories(options.out_dir);
  HopperRunner runner(scene, options);
  return runner.Run();
}

}  // namespace silo::hopper
