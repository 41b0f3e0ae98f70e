// A hopper run's own state (phases, settle, opening, output schedule, counters of work) and its
// place in a checkpoint: checkpoint.bin holds the solver's state (dem::Simulation::SaveState) and
// these sections ("run.*"), written and read here only, so that save and restore cannot drift
// apart. Settled packings (<packing cache>/<fill key>.packing) hold the solver's state and
// "packing.scalars". Private to hopper_run.cpp.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "silo/core/checkpoint_file.hpp"
#include "silo/hopper/discharge_measurement.hpp"
#include "silo/hopper/scene.hpp"

namespace silo::hopper {

/// Everything a run decides on besides its measurements, so that a checkpoint carries it all.
struct RunState {
  int phase = 0;  // 0: settling, 1: discharging
  bool settled = false;
  double settle_time = 0;  // [s]
  std::int64_t settle_steps = 0;
  double t_open = 0;           // [s]
  double initial_mass = 0;     // [kg]
  double removed_before = 0;   // mass the sink removed before the opening [kg]
  double next_checkpoint = 0;  // [s]
  OutputSchedule outputs;
  // Wall time of this run's earlier processes [s]; a checkpoint holds the run's wall time up to
  // it, so that a resumed process (after a stop or a crash) continues from there.
  double wall_time_before = 0;
  // Steps of the current settle chunk or sample interval not yet run (a stop between two
  // kStopPollSteps slices leaves some for the resumed run).
  std::int64_t pending_steps = 0;
  // Sum over the steps this run executed of the particles present: the work actually done (a
  // discharging hopper empties, and a reused packing's settle steps were done by another run).
  double particle_steps = 0;
  // Of the solver's thread adapter (dem/thread_adapter.hpp), over every process of this run:
  // how often it changed the thread count and how many steps it ran on one thread.
  std::int64_t thread_switches = 0;
  std::int64_t one_thread_steps = 0;
};

/// Hash of what determines the settled packing: everything but the discharge, the outputs and
/// the names (and k when the fill settles without cohesion).
std::string FillKey(const HopperScene& scene);
/// Hash of the whole scene but its file name: a checkpoint resumes only the scene it was made for.
std::string SceneKey(const HopperScene& scene);

void SaveRunState(CheckpointFile& f, const HopperScene& scene, const RunState& state,
                  const DischargeMeasurement& measurement);

/// What a checkpoint's values must agree with (known only at restore).
struct RunCheckpointLimits {
  std::size_t field_count = 0;         ///< field times of the scene
  std::int64_t max_pending_steps = 0;  ///< the longer of a settle chunk and a sample interval
  int profile_bins = 0;
  std::uint32_t next_particle_id = 0;
  double time = 0;  ///< the restored solver's time [s]
};

struct RestoredRun {
  RunState state;
  DischargeSeries series;
  std::vector<std::uint32_t> crossed, above;
  double crossed_mass = 0;
  std::optional<double> below_since;
  bool arched = false;
};

/// Error unless `f` (read from `path`) was written for `scene` (checked before anything is
/// restored).
void CheckCheckpointScene(const CheckpointFile& f, const std::string& path,
                          const HopperScene& scene);

/// Reads and checks the "run.*" sections of `f` (read from `path`, for the messages); throws
/// CheckpointError naming the section and the rule it broke. Reads both the named sections and the
/// positional "run.scalars" of older checkpoints.
RestoredRun ReadRunState(const CheckpointFile& f, const std::string& path,
                         const RunCheckpointLimits& limits);

/// A settled packing's scalars.
struct PackingState {
  bool settled = false;
  double settle_time = 0;  // [s]
  std::int64_t settle_steps = 0;
};
void SavePackingState(CheckpointFile& f, const PackingState& packing);
PackingState ReadPackingState(const CheckpointFile& f, const std::string& path);

}  // namespace silo::hopper
