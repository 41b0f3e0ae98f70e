#include "run_checkpoint.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string_view>

#include "silo/core/error.hpp"
#include "silo/hopper/scene_io.hpp"

namespace silo::hopper {

namespace {

// The run's scalar state in a checkpoint, one named section each ("run.phase", ...), written and
// read through this one table (issue 15). `max` < 0: any finite value >= 0; else a whole number in
// [0, max] (max_key names a limit known only at restore: 1 the field count, 2 the steps of one
// chunk). Checkpoints before the names kept the same fields in this order in one array,
// "run.scalars" (12 to 14 values, the first 14 fields); they are still read.
struct RunScalarField {
  const char* name;
  const char* meaning;
  double max;
  int max_key;
  double (*get)(const RunState&);
  void (*set)(RunState&, double);
  // Added after the named sections: a checkpoint without it resumes with 0 (only counts that
  // report on the run, never values that steer it, may be optional).
  bool optional = false;
};

constexpr RunScalarField kRunScalarFields[] = {
    {"phase", "phase (0 settling, 1 discharging)", 1, 0,
     [](const RunState& s) { return double(s.phase); },
     [](RunState& s, double v) { s.phase = int(v); }},
    {"settled", "settled (0 or 1)", 1, 0, [](const RunState& s) { return double(s.settled); },
     [](RunState& s, double v) { s.settled = v != 0; }},
    {"settle_time", "settle time [s]", -1, 0, [](const RunState& s) { return s.settle_time; },
     [](RunState& s, double v) { s.settle_time = v; }},
    {"settle_steps", "settle steps", 9.0e15, 0,
     [](const RunState& s) { return double(s.settle_steps); },
     [](RunState& s, double v) { s.settle_steps = std::int64_t(v); }},
    {"t_open", "t_open [s]", -1, 0, [](const RunState& s) { return s.t_open; },
     [](RunState& s, double v) { s.t_open = v; }},
    {"initial_mass", "initial mass [kg]", -1, 0, [](const RunState& s) { return s.initial_mass; },
     [](RunState& s, double v) { s.initial_mass = v; }},
    {"removed_before", "mass removed before the opening [kg]", -1, 0,
     [](const RunState& s) { return s.removed_before; },
     [](RunState& s, double v) { s.removed_before = v; }},
    {"next_checkpoint", "next checkpoint time [s]", -1, 0,
     [](const RunState& s) { return s.next_checkpoint; },
     [](RunState& s, double v) { s.next_checkpoint = v; }},
    {"next_field", "next field (index into field_times)", 0, 1,
     [](const RunState& s) { return double(s.outputs.next_field); },
     [](RunState& s, double v) { s.outputs.next_field = std::uint64_t(v); }},
    {"next_snapshot", "next snapshot time [s]", -1, 0,
     [](const RunState& s) { return s.outputs.next_snapshot; },
     [](RunState& s, double v) { s.outputs.next_snapshot = v; }},
    {"snapshot_index", "snapshot index", 99999, 0,
     [](const RunState& s) { return double(s.outputs.snapshot_index); },
     [](RunState& s, double v) { s.outputs.snapshot_index = std::uint64_t(v); }},
    {"wall_time_before", "wall time up to the checkpoint [s]", -1, 0,
     [](const RunState& s) { return s.wall_time_before; },
     [](RunState& s, double v) { s.wall_time_before = v; }},
    {"particle_steps", "particle-steps so far", -1, 0,
     [](const RunState& s) { return s.particle_steps; },
     [](RunState& s, double v) { s.particle_steps = v; }},
    {"pending_steps", "pending steps", 0, 2,
     [](const RunState& s) { return double(s.pending_steps); },
     [](RunState& s, double v) { s.pending_steps = std::int64_t(v); }},
    {"thread_switches", "thread switches", 9.0e15, 0,
     [](const RunState& s) { return double(s.thread_switches); },
     [](RunState& s, double v) { s.thread_switches = std::int64_t(v); }, true},
    {"one_thread_steps", "steps on one thread", 9.0e15, 0,
     [](const RunState& s) { return double(s.one_thread_steps); },
     [](RunState& s, double v) { s.one_thread_steps = std::int64_t(v); }, true},
};
// Of the old positional array: the first 12 fields were always there, particle_steps and
// pending_steps were added later (absent: 0).
constexpr std::size_t kLegacyRequiredScalars = 12;
constexpr std::size_t kLegacyMaxScalars = 14;

// The per-sample columns, in the order of the checkpoint's sections.
using SeriesColumn = std::pair<const char*, std::vector<double> DischargeSeries::*>;
constexpr SeriesColumn kSeriesColumns[] = {{"run.ts", &DischargeSeries::t},
                                           {"run.v_out", &DischargeSeries::v_outlet},
                                           {"run.mass_flow", &DischargeSeries::mass_flow},
                                           {"run.discharged", &DischargeSeries::discharged},
                                           {"run.left", &DischargeSeries::left},
                                           {"run.solid", &DischargeSeries::solid},
                                           {"run.v_mean", &DischargeSeries::v_mean},
                                           {"run.in_zone", &DischargeSeries::in_zone},
                                           {"run.profile_sum", &DischargeSeries::profile_sum},
                                           {"run.profile_n", &DischargeSeries::profile_n}};

}  // namespace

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

void SaveRunState(CheckpointFile& f, const HopperScene& scene, const RunState& s,
                  const DischargeMeasurement& measurement) {
  f.PutString("run.scene_key", SceneKey(scene));
  for (const RunScalarField& field : kRunScalarFields)
    f.PutDouble(std::string("run.") + field.name, field.get(s));
  for (const auto& [name, column] : kSeriesColumns)
    f.PutDoubles(name, measurement.series().*column);
  f.PutDoubles("run.pvd_times", s.outputs.pvd_times);
  f.PutString("run.pvd_files", s.outputs.pvd_files);
  f.PutU32("run.crossed", measurement.counter().CrossedIds());
  f.PutU32("run.above", measurement.counter().AboveIds());
  f.PutDouble("run.crossed_mass", measurement.counter().total_mass());
  const auto below = measurement.no_flow().below_since();
  f.PutDoubles("run.no_flow", std::vector<double>{below ? 1.0 : 0.0, below.value_or(0.0),
                                                  measurement.no_flow().arched() ? 1.0 : 0.0});
}

void CheckCheckpointScene(const CheckpointFile& f, const std::string& path,
                          const HopperScene& scene) {
  if (f.String("run.scene_key") != SceneKey(scene))
    throw Error("--resume: " + path + " was written for another scene (the scene file changed)");
}

RestoredRun ReadRunState(const CheckpointFile& f, const std::string& path,
                         const RunCheckpointLimits& limits) {
  auto check = [&](bool ok, const std::string& section, const std::string& rule) {
    if (!ok) throw CheckpointError(path, section, ": " + rule);
  };
  RestoredRun r;
  RunState& s = r.state;
  // Named sections, or the positional array of older checkpoints (the same fields in table order).
  const bool named = !f.Has("run.scalars");
  std::vector<double> legacy;
  if (!named) {
    legacy = f.Doubles("run.scalars");
    check(legacy.size() >= kLegacyRequiredScalars && legacy.size() <= kLegacyMaxScalars,
          "run.scalars",
          fmt::format("{} values: must be {} to {}", legacy.size(), kLegacyRequiredScalars,
                      kLegacyMaxScalars));
  }
  const double max_of_key[] = {0, double(limits.field_count), double(limits.max_pending_steps)};
  for (std::size_t i = 0; i < std::size(kRunScalarFields); ++i) {
    const RunScalarField& field = kRunScalarFields[i];
    const std::string section = named ? std::string("run.") + field.name : "run.scalars";
    if (named && field.optional && !f.Has(section)) continue;  // an older checkpoint: 0
    if (named)
      check(f.Has(section) && f.Doubles(section).size() == 1, section,
            "missing, or not one number");
    const double v = named ? f.Double(section) : (i < legacy.size() ? legacy[i] : 0.0);
    check(std::isfinite(v) && v >= 0, section,
          fmt::format("{} = {}: must be finite and >= 0", field.meaning, v));
    const double max = field.max_key > 0 ? max_of_key[field.max_key] : field.max;
    if (max >= 0)
      check(v == std::floor(v) && v <= max, section,
            fmt::format("{} = {}: must be a whole number <= {}", field.meaning, v, max));
    field.set(s, v);
  }
  check(s.t_open <= limits.time, named ? "run.t_open" : "run.scalars",
        fmt::format("t_open = {}: must be <= the time {}", s.t_open, limits.time));
  for (const auto& [name, column] : kSeriesColumns) r.series.*column = f.Doubles(name);
  s.outputs.pvd_times = f.Doubles("run.pvd_times");
  s.outputs.pvd_files = f.String("run.pvd_files");
  const std::size_t samples = r.series.size();
  check(s.phase == 1 || samples == 0, "run.ts",
        fmt::format("{} samples while settling: must be none", samples));
  auto check_finite = [&](const char* name, const std::vector<double>& values) {
    for (std::size_t i = 0; i < values.size(); ++i)
      check(std::isfinite(values[i]), name, fmt::format("[{}] = {}: must be finite", i, values[i]));
  };
  for (const auto& [name, column] : kSeriesColumns) {
    const std::vector<double>& values = r.series.*column;
    const bool profile = std::string_view(name).starts_with("run.profile");
    const std::size_t expected = profile ? samples * std::size_t(limits.profile_bins) : samples;
    check(values.size() == expected, name,
          fmt::format("{} values: must be {} (as many as run.ts{})", values.size(), expected,
                      profile ? " x radial bins" : ""));
    check_finite(name, values);
  }
  check_finite("run.pvd_times", s.outputs.pvd_times);
  for (std::size_t i = 1; i < samples; ++i)
    check(r.series.t[i] >= r.series.t[i - 1], "run.ts",
          fmt::format("[{}] = {} < [{}]: times must not decrease", i, r.series.t[i], i - 1));
  const std::string& files = s.outputs.pvd_files;
  check(std::size_t(std::count(files.begin(), files.end(), '\n')) == s.outputs.pvd_times.size(),
        "run.pvd_files",
        fmt::format("must name one file per line for the {} times of run.pvd_times",
                    s.outputs.pvd_times.size()));
  check(files.find('/') == std::string::npos, "run.pvd_files", "file names must not contain '/'");
  r.crossed = f.U32("run.crossed");
  r.above = f.U32("run.above");
  for (const auto* ids : {&r.crossed, &r.above})
    for (std::size_t i = 0; i < ids->size(); ++i)
      check((*ids)[i] < limits.next_particle_id, ids == &r.crossed ? "run.crossed" : "run.above",
            fmt::format("[{}] = {}: must be < the next particle id {}", i, (*ids)[i],
                        limits.next_particle_id));
  r.crossed_mass = f.Double("run.crossed_mass");
  check(std::isfinite(r.crossed_mass) && r.crossed_mass >= 0, "run.crossed_mass",
        fmt::format("{}: must be finite and >= 0", r.crossed_mass));
  const auto nf = f.Doubles("run.no_flow");
  check(nf.size() == 3, "run.no_flow", fmt::format("{} values: must be 3", nf.size()));
  check((nf[0] == 0 || nf[0] == 1) && (nf[2] == 0 || nf[2] == 1) && std::isfinite(nf[1]),
        "run.no_flow",
        fmt::format("({}, {}, {}): flags must be 0 or 1, the time finite", nf[0], nf[1], nf[2]));
  r.below_since = nf[0] != 0 ? std::optional<double>(nf[1]) : std::nullopt;
  r.arched = nf[2] != 0;
  return r;
}

void SavePackingState(CheckpointFile& f, const PackingState& p) {
  f.PutDoubles("packing.scalars",
               std::vector<double>{p.settled ? 1.0 : 0.0, p.settle_time, double(p.settle_steps)});
}

PackingState ReadPackingState(const CheckpointFile& f, const std::string& path) {
  const auto v = f.Doubles("packing.scalars");
  if (!(v.size() == 3 && (v[0] == 0 || v[0] == 1) && std::isfinite(v[1]) && v[1] >= 0 &&
        v[2] >= 0 && v[2] <= 9e15 && v[2] == std::floor(v[2])))
    throw CheckpointError(
        path, "packing.scalars",
        ": must be 3 values: settled (0 or 1), settle time (finite, >= 0), settle steps "
        "(a whole number >= 0)");
  return {v[0] != 0, v[1], std::int64_t(v[2])};
}

}  // namespace silo::hopper
