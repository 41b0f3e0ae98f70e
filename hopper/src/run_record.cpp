#include "silo/hopper/run_record.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include <set>

#include "silo/core/atomic_file.hpp"
#include "silo/core/error.hpp"
#include "silo/hopper/scene_io.hpp"

namespace silo::hopper {

namespace {

using json = nlohmann::json;

// Keys of version 2, and which a record must have (the others take their defaults: older builds
// did not write them).
const std::set<std::string> kKeys = {"version",
                                     "engine",
                                     "scene",
                                     "scene_file",
                                     "scene_echo",
                                     "geometry",
                                     "completed",
                                     "end_reason",
                                     "arched",
                                     "arched_at",
                                     "mass_flow_steady",
                                     "v_outlet_steady",
                                     "outlet_porosity",
                                     "t76_measured",
                                     "stationary_window",
                                     "particles",
                                     "steps",
                                     "settle_steps",
                                     "settled",
                                     "settle_time",
                                     "packing_reused",
                                     "wall_time_s",
                                     "particle_steps",
                                     "particle_steps_per_second",
                                     "threads",
                                     "thread_switches",
                                     "one_thread_steps",
                                     "initial_mass",
                                     "discharged_mass",
                                     "removed_mass",
                                     "remaining_mass",
                                     "derived",
                                     "depth",
                                     "mass_flow_per_depth",
                                     "liggghts"};
const std::set<std::string> kRequired = {
    "scene",           "completed",       "arched",       "mass_flow_steady",
    "v_outlet_steady", "outlet_porosity", "t76_measured", "stationary_window",
    "particles",       "steps",           "wall_time_s"};

class Reader {
 public:
  Reader(const json& j, std::string source) : j_(j), source_(std::move(source)) {}
  template <typename T>
  void Get(const char* key, T& out) const {
    if (!j_.contains(key)) {
      if (kRequired.count(key)) Fail(key, "", "is missing (a required key of summary.json)");
      return;
    }
    try {
      out = j_.at(key).get<T>();
    } catch (const json::exception&) {
      Fail(key, j_.at(key).dump().substr(0, 80), "has the wrong type");
    }
  }
  [[noreturn]] void Fail(const std::string& key, const std::string& value,
                         const std::string& rule) const {
    throw InputError(InputLocation{source_, 0}, key, value, rule);
  }

 private:
  const json& j_;
  std::string source_;
};

}  // namespace

RunRecord RecordOfRun(const HopperScene& scene, const RunSummary& out,
                      const dem::TimeStepReport& report, double wall_top, double zone_height) {
  RunRecord r;
  r.scene = scene.name;
  r.scene_file = scene.source;
  r.completed = out.completed;
  r.end_reason = out.end_reason;
  r.arched = out.arched;
  if (out.arched) r.arched_at = out.arched_at;
  r.mass_flow_steady = out.mass_flow_steady;
  r.v_outlet_steady = out.v_outlet_steady;
  r.outlet_porosity = out.outlet_porosity;
  r.t76_measured = out.t76_measured;
  r.stationary_found = out.stationary_found;
  r.stationary_start = out.stationary_start;
  r.stationary_end = out.stationary_end;
  r.particles = out.particles;
  r.steps = out.steps;
  r.wall_time_s = out.wall_time_s;
  r.particle_steps = out.particle_steps;
  r.particle_steps_per_second = out.particle_steps_per_second;
  r.thread_switches = out.thread_switches;
  r.one_thread_steps = out.one_thread_steps;
  r.initial_mass = out.initial_mass;
  r.discharged_mass = out.discharged_mass;
  r.remaining_mass = out.remaining_mass;
  r.derived_json = json{
      {"rayleigh_time", report.rayleigh_time},
      {"hertz_time", report.hertz_time},
      {"time_step_bound", report.bound},
      {"time_step", report.time_step},
      {"time_step_fraction", report.fraction},
      {"impact_overlap", report.impact_overlap},
      {"stiffness_at_impact_overlap", report.impact_stiffness},
      {"time_step_warnings", report.warnings},
      {"cone_top_radius", scene.geometry.TopRadius()},
      {"wall_top", wall_top},
      {"outlet_zone_height",
       zone_height}}.dump();
  r.scene_echo = DescribeScene(scene);
  const bool slot = scene.geometry.IsSlot();
  r.geometry = slot ? "slot" : "cone";
  if (slot) {
    r.depth = scene.geometry.depth;
    // Plane flow: the mass flow per unit slot length, as TOMAS' wedge and Beverloo's slot give it.
    r.mass_flow_per_depth = out.mass_flow_steady / scene.geometry.depth;
  }
  return r;
}

std::string RunRecordJson(const RunRecord& r) {
  json j = {{"version", RunRecord::kVersion},  // the keys written are those of kVersion
            {"engine", r.engine},
            {"scene", r.scene},
            {"scene_file", r.scene_file},
            {"completed", r.completed},
            {"end_reason", r.end_reason},
            {"arched", r.arched},
            {"arched_at", r.arched_at ? json(*r.arched_at) : json(nullptr)},
            {"mass_flow_steady", r.mass_flow_steady},
            {"v_outlet_steady", r.v_outlet_steady},
            {"outlet_porosity", r.outlet_porosity},
            {"t76_measured", r.t76_measured},
            {"stationary_window",
             r.stationary_found ? json{{"t_start", r.stationary_start}, {"t_end", r.stationary_end}}
                                : json{{"found", false}, {"reason", r.stationary_reason}}},
            {"particles", r.particles},
            {"steps", r.steps},
            {"settle_steps", r.settle_steps},
            {"settled", r.settled},
            {"settle_time", r.settle_time},
            {"packing_reused", r.packing_reused},
            {"wall_time_s", r.wall_time_s},
            {"particle_steps", r.particle_steps},
            {"particle_steps_per_second", r.particle_steps_per_second},
            {"threads", r.threads},
            {"thread_switches", r.thread_switches},
            {"one_thread_steps", r.one_thread_steps},
            {"initial_mass", r.initial_mass},
            {"discharged_mass", r.discharged_mass},
            {"removed_mass", r.removed_mass},
            {"remaining_mass", r.remaining_mass},
            {"derived", json::parse(r.derived_json)},
            {"scene_echo", r.scene_echo},
            {"geometry", r.geometry}};
  if (r.depth) j["depth"] = *r.depth;
  if (r.mass_flow_per_depth) j["mass_flow_per_depth"] = *r.mass_flow_per_depth;
  if (!r.engine_json.empty()) j[r.engine] = json::parse(r.engine_json);
  return j.dump(2) + "\n";
}

RunRecord ParseRunRecord(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(InputLocation{source, 0}, "summary.json", "",
                     std::string("is not valid JSON: ") + e.what());
  }
  const Reader in(j, source);
  if (!j.is_object()) in.Fail("summary.json", "", "is not a JSON object");
  for (const auto& [key, value] : j.items())
    if (!kKeys.count(key)) in.Fail(key, value.dump().substr(0, 80), "unknown key of summary.json");
  RunRecord r;
  r.version = 0;  // no "version": written before the record had one
  in.Get("version", r.version);
  if (r.version < 0 || r.version > RunRecord::kVersion)
    in.Fail("version", std::to_string(r.version),
            fmt::format("this build reads versions 0 to {} (the run was written by a newer silo)",
                        RunRecord::kVersion));
  in.Get("engine", r.engine);
  in.Get("scene", r.scene);
  in.Get("scene_file", r.scene_file);
  in.Get("scene_echo", r.scene_echo);
  in.Get("geometry", r.geometry);
  in.Get("completed", r.completed);
  in.Get("end_reason", r.end_reason);
  in.Get("arched", r.arched);
  if (j.contains("arched_at") && !j.at("arched_at").is_null()) {
    double t = 0;
    in.Get("arched_at", t);
    r.arched_at = t;
  }
  in.Get("mass_flow_steady", r.mass_flow_steady);
  in.Get("v_outlet_steady", r.v_outlet_steady);
  in.Get("outlet_porosity", r.outlet_porosity);
  in.Get("t76_measured", r.t76_measured);
  const json& w = j.at("stationary_window");
  if (!w.is_object()) in.Fail("stationary_window", w.dump().substr(0, 80), "must be an object");
  r.stationary_found = w.contains("t_end");
  if (r.stationary_found) {
    const Reader win(w, source + " (stationary_window)");
    win.Get("t_start", r.stationary_start);
    win.Get("t_end", r.stationary_end);
  } else if (w.contains("reason") && w.at("reason").is_string()) {
    r.stationary_reason = w.at("reason").get<std::string>();
  }
  in.Get("particles", r.particles);
  in.Get("steps", r.steps);
  in.Get("settle_steps", r.settle_steps);
  in.Get("settled", r.settled);
  in.Get("settle_time", r.settle_time);
  in.Get("packing_reused", r.packing_reused);
  in.Get("wall_time_s", r.wall_time_s);
  in.Get("particle_steps", r.particle_steps);
  in.Get("particle_steps_per_second", r.particle_steps_per_second);
  in.Get("threads", r.threads);
  in.Get("thread_switches", r.thread_switches);
  in.Get("one_thread_steps", r.one_thread_steps);
  in.Get("initial_mass", r.initial_mass);
  in.Get("discharged_mass", r.discharged_mass);
  in.Get("removed_mass", r.removed_mass);
  in.Get("remaining_mass", r.remaining_mass);
  if (j.contains("derived")) r.derived_json = j.at("derived").dump();
  if (j.contains(r.engine) && r.engine != "silo") r.engine_json = j.at(r.engine).dump();
  if (j.contains("depth")) r.depth = j.at("depth").get<double>();
  if (j.contains("mass_flow_per_depth"))
    r.mass_flow_per_depth = j.at("mass_flow_per_depth").get<double>();
  return r;
}

RunRecord ReadRunRecord(const std::string& path) { return ParseRunRecord(ReadFile(path), path); }

void WriteRunRecord(const RunRecord& record, const std::string& path) {
  WriteFileAtomically(path, RunRecordJson(record));
}

}  // namespace silo::hopper
