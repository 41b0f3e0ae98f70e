// One record per run (issue 15): the typed content of a run folder's summary.json, written by
// the run (hopper_run.cpp) and read by everything that uses a finished run (studies, TOMAS fits,
// the cohesion runner, the outlet reduction), so that no reader looks a key up by a string of
// its own. JSON keys are the fields' names; SI units.
//
// Versions: 1 adds "version" and "engine", 2 "thread_switches" and "one_thread_steps"; the text
// always states kVersion, the version whose keys it holds. A summary.json without "version"
// (older builds) is read as version 0 with the same keys. Reading names the file and the key: a
// missing required key, a key of the wrong type, an unknown key, or a newer version are
// InputErrors.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "silo/dem/time_step.hpp"
#include "silo/hopper/hopper_run.hpp"
#include "silo/hopper/scene.hpp"

namespace silo::hopper {

struct RunRecord {
  static constexpr int kVersion = 2;
  int version = kVersion;
  std::string engine = "silo";    ///< "silo" or "liggghts"
  std::string scene, scene_file;  ///< scene name, the file it came from
  std::string scene_echo;         ///< DescribeScene of the scene that ran
  std::string geometry = "cone";  ///< "cone" | "slot"
  bool completed = false;
  std::string end_reason;
  bool arched = false;
  std::optional<double> arched_at;  ///< [s] after the opening
  double mass_flow_steady = 0;      ///< [kg/s] over the stationary window
  double v_outlet_steady = 0;       ///< [m/s]
  double outlet_porosity = 0;       ///< [-]
  double t76_measured = 0;          ///< [s]
  bool stationary_found = false;
  double stationary_start = 0, stationary_end = 0;  ///< [s], when found
  std::string stationary_reason;                    ///< why none, when not found
  std::uint64_t particles = 0;
  std::int64_t steps = 0, settle_steps = 0;
  bool settled = false;
  double settle_time = 0;  ///< [s]
  bool packing_reused = false;
  double wall_time_s = 0;     ///< [s]
  double particle_steps = 0;  ///< work done: sum over steps of the particles present [-]
  double particle_steps_per_second = 0;
  int threads = 1;
  /// RunSummary's: the thread adapter's changes of the count and its steps on one thread (0 in
  /// records that predate them, and for engine "liggghts").
  std::int64_t thread_switches = 0, one_thread_steps = 0;
  double initial_mass = 0, discharged_mass = 0, removed_mass = 0, remaining_mass = 0;  ///< [kg]
  /// Derived quantities of the run (time-step bounds etc.) and engine blocks ("liggghts"), kept
  /// as JSON text: they are reported, not computed with.
  std::string derived_json = "{}";
  std::string engine_json;                           ///< e.g. the "liggghts" block; empty: none
  std::optional<double> depth, mass_flow_per_depth;  ///< slots: [m], [kg/(s m)]

  /// The work of the run: particle_steps, or particles x steps for records that predate it.
  double Work() const {
    return particle_steps > 0 ? particle_steps : double(particles) * double(steps);
  }
};

/// The part of a run's record that every engine fills the same way: from the scene, the run's
/// measured summary, its time-step report and the wall top and outlet-zone height [m] it used.
/// The caller adds what only it knows: the stationary window's reason, the settling, the packing,
/// threads, removed mass, the engine and its block.
RunRecord RecordOfRun(const HopperScene& scene, const RunSummary& summary,
                      const dem::TimeStepReport& report, double wall_top, double zone_height);

std::string RunRecordJson(const RunRecord& record);  ///< summary.json text (2-space indent)
RunRecord ParseRunRecord(const std::string& text, const std::string& source);
RunRecord ReadRunRecord(const std::string& path);
/// The record of the run in `run_dir` (its summary.json).
inline RunRecord ReadRunRecordIn(const std::string& run_dir) {
  return ReadRunRecord(run_dir + "/summary.json");
}
void WriteRunRecord(const RunRecord& record, const std::string& path);  ///< atomically

}  // namespace silo::hopper
