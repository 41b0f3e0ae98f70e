#include "liggghts_deck_info.hpp"

#include <nlohmann/json.hpp>

#include "silo/core/atomic_file.hpp"
#include "silo/core/error.hpp"

namespace silo::hopper {

std::string DeckInfoJson(const LiggghtsDeckInfo& i) {
  const auto& r = i.time_step_report;
  const nlohmann::json j = {{"format", i.format},
                            {"time_step", i.time_step},
                            {"sample_steps", i.sample_steps},
                            {"settle_chunk_steps", i.settle_chunk_steps},
                            {"particles", i.particles},
                            {"insertion_top", i.insertion_top},
                            {"wall_top", i.wall_top},
                            {"facets", i.facets},
                            {"rings", i.rings},
                            {"processes", i.processes},
                            {"contact_area", i.contact_area},
                            {"curvature_deg", i.curvature_deg},
                            {"missing", i.missing},
                            {"scene_file", i.scene_file},
                            {"time_step_report",
                             {{"rayleigh_time", r.rayleigh_time},
                              {"hertz_time", r.hertz_time},
                              {"bound", r.bound},
                              {"time_step", r.time_step},
                              {"fraction", r.fraction},
                              {"impact_overlap", r.impact_overlap},
                              {"impact_stiffness", r.impact_stiffness},
                              {"warnings", r.warnings}}}};
  return j.dump(2) + "\n";
}

LiggghtsDeckInfo ReadDeckInfo(const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ReadFile(path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError({path, 0}, "", "", std::string("not valid JSON: ") + e.what());
  }
  auto get = [&](const nlohmann::json& o, const char* key, auto& out) {
    if (!o.contains(key))
      throw InputError({path, 0}, key, "",
                       "missing: re-export the deck with silo dem export liggghts");
    try {
      o.at(key).get_to(out);
    } catch (const nlohmann::json::exception&) {
      throw InputError({path, 0}, key, o.at(key).dump(), "wrong type");
    }
  };
  LiggghtsDeckInfo i;
  get(j, "format", i.format);
  if (i.format != 1) throw InputError({path, 0}, "format", std::to_string(i.format), "must be 1");
  get(j, "time_step", i.time_step);
  get(j, "sample_steps", i.sample_steps);
  get(j, "settle_chunk_steps", i.settle_chunk_steps);
  get(j, "particles", i.particles);
  get(j, "insertion_top", i.insertion_top);
  get(j, "wall_top", i.wall_top);
  get(j, "facets", i.facets);
  get(j, "rings", i.rings);
  get(j, "processes", i.processes);
  get(j, "contact_area", i.contact_area);
  get(j, "curvature_deg", i.curvature_deg);
  get(j, "missing", i.missing);
  get(j, "scene_file", i.scene_file);
  if (!(i.time_step > 0))
    throw InputError({path, 0}, "time_step", std::to_string(i.time_step), "must be > 0 [s]");
  if (i.sample_steps < 1)
    throw InputError({path, 0}, "sample_steps", std::to_string(i.sample_steps), "must be >= 1");
  nlohmann::json r;
  get(j, "time_step_report", r);
  auto& t = i.time_step_report;
  get(r, "rayleigh_time", t.rayleigh_time);
  get(r, "hertz_time", t.hertz_time);
  get(r, "bound", t.bound);
  get(r, "time_step", t.time_step);
  get(r, "fraction", t.fraction);
  get(r, "impact_overlap", t.impact_overlap);
  get(r, "impact_stiffness", t.impact_stiffness);
  get(r, "warnings", t.warnings);
  return i;
}

}  // namespace silo::hopper
