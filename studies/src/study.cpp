#include "silo/studies/study.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <future>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>

#include "silo/calibration/discharge_rate.hpp"
#include "silo/calibration/tomas_fit.hpp"
#include "silo/core/atomic_file.hpp"
#include "silo/core/csv.hpp"
#include "silo/core/error.hpp"
#include "silo/core/input_table.hpp"
#include "silo/core/units.hpp"
#include "silo/dem/contact_curve.hpp"
#include "silo/hopper/run_cache.hpp"
#include "silo/hopper/run_fit.hpp"
#include "silo/hopper/run_pool.hpp"
#include "silo/hopper/run_record.hpp"
#include "silo/hopper/scene_io.hpp"
#include "silo/hopper/scene_variants.hpp"
#include "silo/studies/shear_speed_vs_error.hpp"
#include "silo/tomas/outflow_prediction.hpp"

namespace silo::studies {

using namespace hopper;  // a study is made of the experiment's scenes and runs

namespace fs = std::filesystem;

namespace {
const StudyCase& CaseNamed(const Study& study, const std::string& name) {
  return *std::find_if(study.cases.begin(), study.cases.end(),
                       [&](const StudyCase& x) { return x.name == name; });
}
// A list in which each entry names one thing to run: a repeat would run (or record) it twice.
template <class T>
void RequireDistinct(const InputTable& t, const char* key, const std::vector<T>& list) {
  for (std::size_t i = 0; i < list.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (list[i] == list[j])
        t.Fail(key, fmt::format("{} is listed twice: each entry must be distinct", list[i]));
}

}  // namespace

Study ReadStudy(const std::string& path) {
  const InputTable t = InputTable::ParseFile(path);
  Study s;
  s.source = path;
  s.name = t.GetString("name", fs::path(path).stem().string());
  const std::string scene = t.RequireString("scene");
  s.scene_path = (fs::path(path).parent_path() / scene).string();
  if (!fs::exists(s.scene_path)) t.Fail("scene", "no such file: " + s.scene_path);
  s.threads = static_cast<int>(t.GetInt("threads", 1, 1, 1024));  // OpenMP threads per DEM run
  s.jobs = static_cast<int>(t.GetInt("jobs", 1, 1, 64));          // DEM runs at once
  // Added to every fill seed of the study (discharges and outlet reductions): a second study
  // with another offset is an independent replicate of the whole study (issue 33).
  s.seed_offset = static_cast<int>(t.GetInt("seed_offset", 0, 0, 1000000));
  s.engine.name = t.GetChoice("engine", {"silo", "liggghts"}, "silo");  // docs/liggghts.md
  s.engine.processes =
      static_cast<int>(t.GetInt("processes", 1, 1, 100000));   // MPI processes (liggghts)
  s.engine.allow_missing = t.GetStringArray("allow_missing");  // liggghts: "drag" may be dropped
  for (const auto& m : s.engine.allow_missing)
    if (m != "drag")
      t.Fail("allow_missing", "\"" + m + "\": only \"drag\" may be dropped (docs/liggghts.md)");
  for (const InputTable& c : t.TableArray("case")) {
    StudyCase sc;
    sc.name = c.RequireString("name");
    if (sc.name.empty()) c.Fail("name", "must not be empty (it names the case's rows and runs)");
    for (const auto& other : s.cases)
      if (other.name == sc.name) c.Fail("name", "case defined twice");
    sc.cohesion_energy_density =
        ReadOptionalQuantity(c, "cohesion_energy_density", Dimension::kEnergyDensity);
    if (sc.cohesion_energy_density && *sc.cohesion_energy_density < 0)
      c.Fail("cohesion_energy_density", "must be >= 0");
    sc.outlet_diameter = ReadOptionalQuantity(c, "outlet_diameter", Dimension::kLength);
    if (sc.outlet_diameter && !(*sc.outlet_diameter > 0))
      c.Fail("outlet_diameter", "must be > 0 [m]");
    sc.youngs_modulus = ReadOptionalQuantity(c, "youngs_modulus", Dimension::kPressure);
    if (sc.youngs_modulus && !(*sc.youngs_modulus > 0))
      c.Fail("youngs_modulus", "must be > 0 [Pa]");
    sc.rescale_cohesion = c.GetBool("rescale_cohesion", false);
    if (sc.rescale_cohesion && !sc.youngs_modulus)
      c.Fail("rescale_cohesion", "only with youngs_modulus");
    if (const auto f = c.OptionalDouble("step_fraction")) {
      if (!(*f > 0 && *f <= 1)) c.Fail("step_fraction", "must be in (0, 1]");
      sc.step_fraction = *f;
    }
    sc.fill_height = ReadOptionalQuantity(c, "fill_height", Dimension::kLength);
    sc.max_time = ReadOptionalQuantity(c, "max_time", Dimension::kTime);
    if (sc.max_time && !(*sc.max_time > 0)) c.Fail("max_time", "must be > 0 [s]");
    if (sc.fill_height && !(*sc.fill_height > 0)) c.Fail("fill_height", "must be > 0 [m]");
    if (c.Has("drag")) sc.drag = c.GetBool("drag", true);
    sc.label = c.GetString("label", "");
    sc.group = c.GetString("group", "");
    if (const auto v = c.OptionalDouble("paper_b_min_over_b")) {
      if (!(*v > 0 && *v <= 1)) c.Fail("paper_b_min_over_b", "must be in (0, 1]");
      sc.paper_b_min_over_b = *v;
    }
    sc.paper_cohesion_energy_density =
        ReadOptionalQuantity(c, "paper_cohesion_energy_density", Dimension::kEnergyDensity);
    if (sc.paper_cohesion_energy_density && !(*sc.paper_cohesion_energy_density >= 0))
      c.Fail("paper_cohesion_energy_density", "must be >= 0 [J/m^3]");
    sc.discharge = c.GetBool("discharge", true);
    sc.bmin_start = c.GetDoubleArray("bmin_start");
    sc.bmin_seeds = static_cast<int>(c.GetInt("bmin_seeds", 0, 0, 1000));
    sc.bmin_max_seeds = static_cast<int>(c.GetInt("bmin_max_seeds", sc.bmin_seeds, 0, 1000));
    if (sc.bmin_max_seeds < sc.bmin_seeds) c.Fail("bmin_max_seeds", "must be >= bmin_seeds");
    sc.bmin_max_runs = static_cast<int>(c.GetInt("bmin_max_runs", 0, 0, 100000));
    for (double f : sc.bmin_start)
      if (!(f > 0 && f <= 1)) c.Fail("bmin_start", fmt::format("{}: each must be in (0, 1]", f));
    s.cases.push_back(sc);
  }
  if (s.cases.empty()) throw InputError(t.Where(), "case", "", "at least one [[case]] is required");
  if (const auto b = t.OptionalTable("bmin")) {
    BminSpec spec = ReadBminSpec(*b, true);
    RequireDistinct(*b, "cases", spec.cases);
    for (const auto& name : spec.cases) {
      bool known = false;
      for (const auto& c : s.cases) known = known || c.name == name;
      if (!known) b->Fail("cases", "names no [[case]]: " + name);
    }
    s.bmin = spec;
  }
  if (const auto v = t.OptionalTable("speed_vs_error")) {
    SpeedVsErrorSpec spec;
    spec.reference = v->RequireString("reference");
    bool known = false;
    for (const auto& c : s.cases) known = known || c.name == spec.reference;
    if (!known) v->Fail("reference", "names no [[case]]");
    spec.tolerance = v->GetDouble("tolerance", spec.tolerance);
    if (!(spec.tolerance > 0 && spec.tolerance < 1)) v->Fail("tolerance", "must be in (0, 1)");
    s.speed_vs_error = spec;
  }
  if (const auto v = t.OptionalTable("shear_test")) {
    ShearTestSpec spec = ReadShearTestSpec(*v, fs::path(path).parent_path().string());
    RequireDistinct(*v, "cases", spec.cases);
    RequireDistinct(*v, "seeds", spec.seeds);
    for (const auto& name : spec.cases) {
      bool known = false;
      for (const auto& c : s.cases) known = known || c.name == name;
      if (!known) v->Fail("cases", "names no [[case]]: " + name);
    }
    s.shear_test = spec;
  }
  t.RejectUnknownKeys();
  s.base = ReadScene(s.scene_path);
  s.base.fill.seed += std::uint64_t(s.seed_offset);
  if (s.bmin && s.bmin->seed_from_previous) {  // the seeding relies on b_min growing with k
    double previous = -1;
    for (const auto& name : s.bmin->cases) {
      const double k =
          ApplyCase(s.base, CaseNamed(s, name)).particle_particle.cohesion_energy_density;
      if (k < previous)
        throw InputError(InputLocation{path, 0}, "bmin.cases", name,
                         "with seed_from_previous the cases must be in order of increasing "
                         "cohesion energy density");
      previous = k;
    }
  }
  for (const auto& c : s.cases) {
    std::string message;
    if (!ApplyCase(s.base, c).IsValid(&message))
      throw InputError(InputLocation{path, 0}, "case " + c.name, "", message);
  }
  return s;
}

void AddSeedOffset(Study& study, int offset) {
  if (offset < 0)
    throw InputError(InputLocation{study.source, 0}, "seed_offset", std::to_string(offset),
                     "must be >= 0");
  study.seed_offset += offset;
  study.base.fill.seed += std::uint64_t(offset);
}

void ScaleReplicateBudgets(Study& study, int factor) {
  if (factor < 1)
    throw InputError(InputLocation{study.source, 0}, "--bmin-budget-scale", std::to_string(factor),
                     "must be >= 1");
  for (StudyCase& c : study.cases) c.bmin_max_runs *= factor;
  if (study.bmin) study.bmin->max_runs *= factor;
}

void SkipGroups(Study& study, const std::vector<std::string>& groups) {
  for (const std::string& g : groups) {
    const bool known = std::any_of(study.cases.begin(), study.cases.end(),
                                   [&](const StudyCase& c) { return c.group == g; });
    if (!known)
      throw InputError(InputLocation{study.source, 0}, "--skip-group", g, "no case has this group");
  }
  auto skipped = [&](const std::string& name) {
    for (const StudyCase& c : study.cases)
      if (c.name == name) return std::find(groups.begin(), groups.end(), c.group) != groups.end();
    return false;
  };
  auto filter = [&](std::vector<std::string>& names) {
    names.erase(std::remove_if(names.begin(), names.end(), skipped), names.end());
  };
  if (study.bmin) filter(study.bmin->cases);
  if (study.shear_test) filter(study.shear_test->cases);
  if (study.bmin && study.bmin->cases.empty()) study.bmin.reset();
  if (study.shear_test && study.shear_test->cases.empty()) study.shear_test.reset();
  study.cases.erase(std::remove_if(study.cases.begin(), study.cases.end(),
                                   [&](const StudyCase& c) {
                                     return std::find(groups.begin(), groups.end(), c.group) !=
                                            groups.end();
                                   }),
                    study.cases.end());
  if (study.cases.empty())
    throw InputError(InputLocation{study.source, 0}, "--skip-group", "", "every case is left out");
}

HopperScene ApplyCase(const HopperScene& base, const StudyCase& c) {
  HopperScene s = base;
  if (c.cohesion_energy_density) s = WithCohesion(s, *c.cohesion_energy_density, true);
  if (c.outlet_diameter) s = WithOutlet(s, *c.outlet_diameter);
  if (c.youngs_modulus) s = WithYoungsModulus(s, *c.youngs_modulus, c.rescale_cohesion);
  if (c.step_fraction) {
    s.time.step.reset();
    s.time.step_fraction = *c.step_fraction;
  }
  if (c.fill_height) {
    s.fill.count = 0;
    s.fill.height = *c.fill_height;
  }
  if (c.drag) s.drag = *c.drag;
  if (c.max_time) s.discharge.max_time = *c.max_time;
  s.name = base.name + "_" + c.name;
  return s;
}

namespace {

using json = nlohmann::json;

CaseResult ReadCaseResult(const StudyCase& c, const HopperScene& scene, const std::string& dir) {
  CaseResult cr;
  cr.name = c.name;
  cr.run_dir = dir;
  const RunRecord record = ReadRunRecordIn(dir);
  cr.arched = record.arched;
  cr.v_outlet_steady = record.v_outlet_steady;
  cr.mass_flow_steady = record.mass_flow_steady;
  cr.outlet_porosity = record.outlet_porosity;
  cr.t76_measured = record.t76_measured;
  cr.wall_time_s = record.wall_time_s;
  cr.particle_steps_per_second = record.particle_steps_per_second;
  const calibration::DischargeCurve curve =
      calibration::ReadDischargeCurve(dir + "/timeseries.csv");
  if (!curve.mass.empty() && curve.mass.back() > 0) {
    try {
      const calibration::BulkRate rate = calibration::BulkMassFlow(curve);
      const CsvTable ts = CsvTable::Read(dir + "/timeseries.csv");
      const auto t = ts.ColumnValues("t"), v = ts.ColumnValues("v_outlet");
      double sum = 0;
      int n = 0;
      for (std::size_t i = 0; i < t.size(); ++i)
        if (t[i] >= rate.t_begin && t[i] <= rate.t_end) {
          sum += v[i];
          ++n;
        }
      cr.bulk = n > 0;
      cr.mass_flow_bulk = rate.rate;
      cr.v_outlet_bulk = n > 0 ? sum / n : 0.0;
    } catch (const calibration::CalibrationError&) {  // too few samples: no bulk values
    }
  }
  if (const auto fit = FitTomasToRun(scene, dir, &cr.fit_note)) {
    cr.fitted = true;
    cr.t76 = fit->t76;
    cr.t76_stderr = fit->t76_stderr;
    cr.b_min = fit->b_min;
    cr.b_min_stderr = fit->b_min_stderr;
    cr.rms = fit->rms;
    cr.r2 = fit->r2;
    cr.v_st_fit = fit->v_st;
  }
  return cr;
}

// Eq. (1) without fitting: b_min from the outlet reduction, the run's outlet porosity, t76 from
// geometry and drag (what the paper's Fig. 4 lines are).
void PredictWithoutFit(CaseResult& cr, const HopperScene& scene, const BminResult& br) {
  if (cr.outlet_porosity <= 0 || br.b_min_over_b >= 1) return;
  cr.b_min_reduction = br.b_min_over_b * br.outlet_diameter;
  tomas::OutflowParameters p = TomasParametersOf(scene, std::clamp(cr.outlet_porosity, 0.3, 0.95));
  p.b_min = cr.b_min_reduction;
  const tomas::OutflowPrediction pred = tomas::Predict(p);
  if (!pred.discharges) return;
  cr.predicted = true;
  cr.v_st_predicted = pred.v_st;
  cr.t76_predicted = pred.t76.value_or(0.0);
  cr.mass_flow_predicted = pred.mass_flow_st;
}

json CaseJson(const StudyCase& c, const HopperScene& scene, const CaseResult& cr) {
  json j = {
      {"name", cr.name},
      {"run_dir", cr.run_dir},
      {"arched", cr.arched},
      {"cohesion_energy_density", scene.particle_particle.cohesion_energy_density},
      {"outlet_diameter", scene.geometry.outlet_diameter},
      {"v_outlet_steady", cr.v_outlet_steady},
      {"mass_flow_steady", cr.mass_flow_steady},
      {"outlet_porosity", cr.outlet_porosity},
      {"t76_measured", cr.t76_measured},
      {"mass_flow_bulk", cr.mass_flow_bulk},
      {"v_outlet_bulk", cr.v_outlet_bulk},
      {"tomas_fit", cr.fitted ? json{{"t76", cr.t76},
                                     {"t76_stderr", cr.t76_stderr},
                                     {"b_min", cr.b_min},
                                     {"b_min_stderr", cr.b_min_stderr},
                                     {"b_min_over_b", cr.b_min / scene.geometry.outlet_diameter},
                                     {"v_st", cr.v_st_fit},
                                     {"rms", cr.rms},
                                     {"r2", cr.r2}}
                              : json{{"note", cr.fit_note}}},
      {"wall_time_s", cr.wall_time_s},
      {"particle_steps_per_second", cr.particle_steps_per_second},
      {"label", c.label},
      {"group", c.group}};
  if (c.paper_b_min_over_b) j["paper_b_min_over_b"] = *c.paper_b_min_over_b;
  if (c.paper_cohesion_energy_density)
    j["paper_cohesion_energy_density"] = *c.paper_cohesion_energy_density;
  if (cr.predicted)
    j["tomas_predicted"] = {{"b_min", cr.b_min_reduction},
                            {"v_st", cr.v_st_predicted},
                            {"t76", cr.t76_predicted},
                            {"mass_flow", cr.mass_flow_predicted},
                            {"porosity", std::clamp(cr.outlet_porosity, 0.3, 0.95)},
                            {"dem_over_predicted_v_st", cr.v_outlet_steady / cr.v_st_predicted}};
  return j;
}

// Fig. 1's force-displacement curves of the cases' cohesion levels with the base material,
// written as data so that the report only reads files.
void WriteContactCurves(const Study& study, const std::string& out_dir) {
  dem::ContactCurveOptions o;
  o.material = study.base.materials.at(study.base.MaterialIndex(study.base.particles.material));
  o.diameter = study.base.particles.MeanDiameter();
  o.restitution = study.base.particle_particle.restitution;
  o.model = study.base.cohesion_model == dem::CohesionChoice::kSjkr2 ? dem::CohesionChoice::kSjkr2
                                                                     : dem::CohesionChoice::kSjkr;
  o.max_overlap_fraction = 0.02;
  o.cohesion.clear();
  for (const StudyCase& c : study.cases) {
    const double k = ApplyCase(study.base, c).particle_particle.cohesion_energy_density;
    if (std::find(o.cohesion.begin(), o.cohesion.end(), k) == o.cohesion.end())
      o.cohesion.push_back(k);
  }
  CsvWriter csv({"cohesion", "branch", "overlap", "normal_force", "elastic_force", "damping_force",
                 "cohesion_force"});
  for (const auto& pt : dem::ComputeContactCurve(o))
    csv.AddRow({pt.cohesion, double(pt.branch), pt.overlap, pt.normal_force, pt.elastic_force,
                pt.damping_force, pt.cohesion_force});
  csv.Write(out_dir + "/contact_curve.csv");
}

json CurveJson(const calibration::ArchingCurve& p, double b0) {
  json j = {{"model", calibration::ArchingModelName(p.model)},
            {"confidence", p.confidence},
            {"fitted", p.fitted},
            {"separated", p.separated},
            {"b50_over_b", p.b50 / b0},
            {"b50_interval", {p.b50_low / b0, p.b50_high / b0}},
            {"b10_over_b", p.b10 / b0},
            {"b90_over_b", p.b90 / b0},
            {"interval_open_low", p.interval_open_low},
            {"interval_open_high", p.interval_open_high},
            {"location", p.location},
            {"scale", p.scale},
            {"log_likelihood", p.log_likelihood},
            {"observations", p.observations},
            {"arches", p.arches},
            {"note", p.note}};
  if (p.model == calibration::ArchingModel::kRate) j["exposure"] = p.exposure;
  return j;
}

// The replicate-fill keys of a [bmin] case (issue 33): the fitted curve, every run's outcome,
// the verdict rule and what the same runs give under other holds and windows.
void AddReplicateJson(json& j, const BminResult& br, const BminSpec& spec) {
  const double b0 = br.outlet_diameter;
  const calibration::ArchingCurve& p = *br.probability;
  json probability = CurveJson(p, b0);
  if (p.fitted) {
    double lo = b0;
    for (const auto& o : br.outcomes) lo = std::min(lo, o.outlet);
    lo /= 1.15;
    json curve = json::array();
    for (int i = 0; i <= 60; ++i) {
      const double b = lo * std::pow(b0 / lo, i / 60.0);
      curve.push_back({b / b0, p.ProbabilityOfArch(b)});
    }
    probability["curve"] = curve;
  }
  j["probability"] = probability;
  j["verdict_rule"] = br.verdict_rule;
  j["seeds_per_outlet"] = {{"min", br.seeds_min}, {"max", br.seeds_max}};
  j["max_time"] = spec.max_time;
  j["cap"] = spec.RunTime();
  json outcomes = json::array();
  for (const auto& o : br.outcomes)
    outcomes.push_back({{"outlet_diameter", o.outlet},
                        {"outlet_over_b", o.outlet / b0},
                        {"seed", o.seed},
                        {"outcome", OutcomeName(o.verdict.outcome)},
                        {"outcome_at_max_time", OutcomeName(o.at_max_time)},
                        {"arched", o.verdict.arched},
                        {"time", o.verdict.time},
                        {"grains", o.verdict.grains},
                        {"discharged_fraction", o.verdict.discharged_fraction},
                        {"particle_steps", o.particle_steps},
                        {"run_dir", o.run_dir}});
  j["outcomes"] = outcomes;
  j["dem_runs"] = br.outcomes.size();
  j["particle_steps"] = br.particle_steps;
  json sensitivity = json::array();
  for (const auto& s : br.sensitivity) {
    json row = CurveJson(s.curve, b0);
    row["no_flow_hold"] = s.hold;
    row["window"] = s.window;
    row["undecided"] = s.undecided;
    sensitivity.push_back(row);
  }
  if (!sensitivity.empty()) j["verdict_sensitivity"] = sensitivity;
}

json BminJson(const BminResult& br, const StudyCase& c, const BminSpec& spec, double k) {
  json runs = json::array();
  for (const auto& [b, a] : br.runs) runs.push_back({{"outlet_diameter", b}, {"arched", a}});
  json j = {{"name", br.name},
            {"outlet_diameter", br.outlet_diameter},
            {"b_min_over_b", br.b_min_over_b},
            {"bracket", {br.bracket_low, br.bracket_high}},
            {"note", br.note},
            {"runs", runs},
            {"non_monotone", br.non_monotone},
            {"cohesion_energy_density", k},
            {"fill_height_factor", spec.fill_height_factor},
            {"scale", spec.log_scale ? "log" : "linear"},
            {"label", c.label},
            {"group", c.group}};
  if (c.paper_b_min_over_b) j["paper_b_min_over_b"] = *c.paper_b_min_over_b;
  if (c.paper_cohesion_energy_density)
    j["paper_cohesion_energy_density"] = *c.paper_cohesion_energy_density;
  if (br.probability) AddReplicateJson(j, br, spec);
  return j;
}

}  // namespace

namespace {

// What the steps of one study share: the study, its run pool and slots (the discharges, the
// outlet reduction and the shear tests never run more than `jobs` things at once), the counts.
struct StudyRun {
  StudyRun(const Study& s, const std::string& dir, bool show)
      : study(s), out_dir(dir), progress(show), slots(s.jobs) {
    pool.runs_dir = out_dir + "/runs";
    pool.jobs = study.jobs;
    pool.threads = study.threads;
    pool.engine = study.engine;
    pool.progress = progress;
    pool.slots = &slots;
  }
  std::vector<CachedRun> RunAll(const std::vector<HopperScene>& scenes) {
    std::vector<CachedRun> runs = RunOrReuseAll(scenes, pool);
    const std::lock_guard<std::mutex> lock(count_mutex);
    for (const CachedRun& r : runs) (r.reused ? result.cached_runs : result.dem_runs) += 1;
    return runs;
  }
  const Study& study;
  std::string out_dir;
  bool progress;
  RunSlots slots;
  RunPoolOptions pool;
  std::mutex count_mutex;
  StudyResult result;
};

// The discharges of all cases, started in the background, longest first (max_time, then k: a
// cohesive level discharges slowly and keeps its particles), so that the last one does not leave
// a core idle.
struct Discharges {
  std::vector<const StudyCase*> cases;
  std::vector<HopperScene> scenes;
  std::shared_future<std::vector<CachedRun>> runs;  ///< in case order
};

Discharges StartDischarges(StudyRun& run) {
  Discharges d;
  for (const StudyCase& c : run.study.cases)
    if (c.discharge) {
      d.cases.push_back(&c);
      d.scenes.push_back(ApplyCase(run.study.base, c));
    }
  if (run.progress)
    std::cerr << fmt::format(
        "study {}: {} discharges and the outlet reduction, {} DEM runs at a time\n", run.study.name,
        d.scenes.size(), run.study.jobs);
  std::vector<std::size_t> order(d.scenes.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  const std::vector<HopperScene>& scenes = d.scenes;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const auto key = [&](std::size_t i) {
      return std::make_pair(scenes[i].discharge.max_time,
                            scenes[i].particle_particle.cohesion_energy_density);
    };
    return key(a) > key(b);
  });
  d.runs = std::async(std::launch::async, [&run, scenes = d.scenes, order] {
             std::vector<HopperScene> ordered;
             for (std::size_t i : order) ordered.push_back(scenes[i]);
             const std::vector<CachedRun> ordered_runs = run.RunAll(ordered);
             std::vector<CachedRun> in_case_order(scenes.size());
             for (std::size_t i = 0; i < order.size(); ++i)
               in_case_order[order[i]] = ordered_runs[i];
             return in_case_order;
           }).share();
  return d;
}

// The shear tests of the chosen cases' material, in the background on the same slots.
std::future<std::vector<ShearTestCaseResult>> StartShearTests(StudyRun& run) {
  if (!run.study.shear_test) return {};
  std::vector<std::pair<std::string, HopperScene>> tested;
  for (const std::string& name : run.study.shear_test->cases)
    tested.emplace_back(name, ApplyCase(run.study.base, CaseNamed(run.study, name)));
  if (run.progress)
    std::cerr << fmt::format("study {}: shear tests of {} cases x {} seeds x {} settings\n",
                             run.study.name, tested.size(), run.study.shear_test->seeds.size(),
                             run.study.shear_test->settings.size());
  return std::async(std::launch::async, [&run, tested] {
    return RunShearTestStep(*run.study.shear_test, tested, run.out_dir, &run.slots,
                            run.study.threads, run.progress);
  });
}

// Table 2: b_min/b of the [bmin] cases by outlet reduction (outlet_reduction.hpp).
json RunOutletReduction(StudyRun& run, const Discharges& discharges) {
  json bmin = json::array();
  if (!run.study.bmin) return bmin;
  const Study& study = run.study;
  const std::vector<const StudyCase*>& discharged = discharges.cases;
  const std::vector<HopperScene>& scenes = discharges.scenes;
  const std::shared_future<std::vector<CachedRun>>& discharge_runs = discharges.runs;
  StudyResult& result = run.result;
  auto run_all = [&](const std::vector<HopperScene>& batch) { return run.RunAll(batch); };
  const bool progress = run.progress;
  const BminSpec& spec = *study.bmin;
  // What the discharges say about the full outlet, asked only if it decides a case: its own
  // discharge, or, by monotonicity in k, the discharge of a more cohesive case that flowed.
  std::vector<ReductionCase> reduced;
  for (const std::string& name : spec.cases) {
    ReductionCase rc{
        name, ApplyCase(study.base, CaseNamed(study, name)), std::nullopt, "", {}, {}, 0, 0, 0};
    const StudyCase& sc = CaseNamed(study, name);
    for (double f : sc.bmin_start)
      rc.start_outlets.push_back(f * rc.scene.geometry.outlet_diameter);
    rc.seeds = sc.bmin_seeds;
    rc.max_seeds = sc.bmin_max_seeds;
    rc.max_runs = sc.bmin_max_runs;
    const double k = rc.scene.particle_particle.cohesion_energy_density;
    const double b0 = rc.scene.geometry.outlet_diameter;
    rc.full_outcome = [&, name, k, b0]() -> std::optional<std::pair<bool, std::string>> {
      const std::vector<CachedRun>& runs = discharge_runs.get();
      std::optional<std::pair<bool, std::string>> known;
      for (std::size_t i = 0; i < discharged.size(); ++i) {
        if (scenes[i].geometry.outlet_diameter != b0) continue;
        const bool arched = ArchedInRun(runs[i].dir);
        if (discharged[i]->name == name)
          return std::make_pair(arched, std::string("its discharge run"));
        if (!arched && scenes[i].particle_particle.cohesion_energy_density >= k && !known)
          known =
              std::make_pair(false, "case " + discharged[i]->name + " (k >= this k) flows there");
      }
      return known;
    };
    reduced.push_back(rc);
  }
  const int points = spec.points_per_round > 0 ? spec.points_per_round
                                               : (spec.seed_from_previous ? study.jobs : 1);
  if (progress)
    std::cerr << fmt::format("study {}: b_min by outlet reduction of {} cases\n", study.name,
                             reduced.size());
  if (spec.seeds > 0) {
    // Each case's rounds go on by themselves, all on the study's `jobs` slots: a round of a case
    // with small runs (the floor) does not wait for the slowest run of another case's round (k3,
    // ~100 s). Every case's outlets and outcomes are the same as in one joint batch; only the
    // order in which the runs take the slots changes.
    std::vector<std::future<std::vector<BminResult>>> per_case;
    for (const ReductionCase& rc : reduced)
      per_case.push_back(std::async(std::launch::async, [&, rc] {
        return ReduceOutletsWithSeeds({rc}, spec, points,
                                      [&](const std::vector<HopperScene>& batch) {
                                        std::vector<std::string> dirs;
                                        for (const CachedRun& r : run_all(batch))
                                          dirs.push_back(r.dir);
                                        return dirs;
                                      });
      }));
    for (auto& f : per_case) result.bmin.push_back(f.get().at(0));
  } else
    result.bmin = ReduceOutlets(reduced, spec, points, [&](const std::vector<HopperScene>& batch) {
      std::vector<bool> arched;
      for (const CachedRun& r : run_all(batch)) arched.push_back(ArchedInRun(r.dir));
      return arched;
    });
  for (std::size_t i = 0; i < result.bmin.size(); ++i) {
    const StudyCase& c = CaseNamed(study, spec.cases[i]);
    bmin.push_back(BminJson(result.bmin[i], c, spec,
                            reduced[i].scene.particle_particle.cohesion_energy_density));
  }
  return bmin;
}

// The short-fill rule measured: every outlet a checked case's reduction evaluated, with the full
// fill.
json RunFillChecks(StudyRun& run) {
  json fill_checks = json::array();
  const Study& study = run.study;
  if (!study.bmin || study.fill_check_cases.empty()) return fill_checks;
  StudyResult& result = run.result;
  auto run_all = [&](const std::vector<HopperScene>& batch) { return run.RunAll(batch); };
  const bool progress = run.progress;
  BminSpec full = *study.bmin;
  full.fill_height_factor = 0;
  auto work = [](const std::string& dir, double* particles, double* steps) {
    const RunRecord r = ReadRunRecordIn(dir);
    *particles += double(r.particles);
    *steps += r.particle_steps;
  };
  for (const std::string& name : study.fill_check_cases) {
    std::size_t i = 0;
    while (i < result.bmin.size() && result.bmin[i].name != name) ++i;
    if (i == result.bmin.size())
      throw InputError(InputLocation{study.source, 0}, "--check-fill", name,
                       "names no case of [bmin]");
    const HopperScene scene = ApplyCase(study.base, CaseNamed(study, name));
    std::vector<HopperScene> short_runs, full_runs;
    for (const auto& [b, arched] : result.bmin[i].runs) {
      short_runs.push_back(OutletReductionScene(scene, b, *study.bmin));
      full_runs.push_back(OutletReductionScene(scene, b, full));
    }
    if (progress)
      std::cerr << fmt::format("study {}: fill check of {} ({} full-fill runs)\n", study.name, name,
                               full_runs.size());
    const std::vector<CachedRun> s = run_all(short_runs), f = run_all(full_runs);
    FillCheck check;
    check.name = name;
    check.same_bracket = true;
    json points = json::array();
    for (std::size_t k = 0; k < f.size(); ++k) {
      FillCheckPoint p{result.bmin[i].runs[k].first, ArchedInRun(s[k].dir), ArchedInRun(f[k].dir)};
      check.same_bracket = check.same_bracket && p.arched_short == p.arched_full;
      work(s[k].dir, &check.particles_short, &check.particle_steps_short);
      work(f[k].dir, &check.particles_full, &check.particle_steps_full);
      check.points.push_back(p);
      points.push_back({{"outlet_diameter", p.outlet},
                        {"arched_short_fill", p.arched_short},
                        {"arched_full_fill", p.arched_full}});
    }
    fill_checks.push_back({{"name", name},
                           {"fill_height_factor", study.bmin->fill_height_factor},
                           {"same_bracket", check.same_bracket},
                           {"points", points},
                           {"particles_short_fill", check.particles_short},
                           {"particles_full_fill", check.particles_full},
                           {"particle_steps_short_fill", check.particle_steps_short},
                           {"particle_steps_full_fill", check.particle_steps_full}});
    result.fill_checks.push_back(check);
  }
  return fill_checks;
}

// Every other case against the reference case, and the cheapest one within the tolerance.
json SpeedVsError(const Study& study, StudyResult& result) {
  json speed = json::array();
  const auto& spec = *study.speed_vs_error;
  const auto ref_it = std::find_if(result.cases.begin(), result.cases.end(),
                                   [&](const CaseResult& c) { return c.name == spec.reference; });
  if (ref_it == result.cases.end())
    throw Error("speed_vs_error: the reference case has discharge = false");
  const CaseResult& ref = *ref_it;
  const double b = study.base.geometry.outlet_diameter;
  auto rel = [](double v, double r) { return r != 0 ? std::abs(v - r) / std::abs(r) : 0.0; };
  const SpeedVsErrorRow* best = nullptr;
  for (const CaseResult& c : result.cases) {
    SpeedVsErrorRow row;
    row.name = c.name;
    row.wall_time_s = c.wall_time_s;
    row.particle_steps = ReadRunRecordIn(c.run_dir).Work();
    row.comparable = !c.arched && !ref.arched && c.fitted && ref.fitted;
    if (row.comparable) {
      row.error_mass_flow = rel(c.mass_flow_steady, ref.mass_flow_steady);
      row.error_v_outlet = rel(c.v_outlet_steady, ref.v_outlet_steady);
      row.error_t76 = rel(c.t76, ref.t76);
      row.error_b_min = std::abs(c.b_min - ref.b_min) / b;
      row.worst =
          std::max({row.error_mass_flow, row.error_v_outlet, row.error_t76, row.error_b_min});
    }
    result.speed_vs_error.push_back(row);
  }
  for (const SpeedVsErrorRow& row : result.speed_vs_error)
    if (row.comparable && row.worst <= spec.tolerance &&
        (best == nullptr || row.wall_time_s < best->wall_time_s))
      best = &row;
  result.recommendation = best == nullptr ? "no case is within the tolerance"
                                          : fmt::format(
                                                "{}: the cheapest case within {:.0f} % of the "
                                                "reference ({:.3g} s against {:.3g} s, "
                                                "worst error {:.1f} %)",
                                                best->name, 100 * spec.tolerance, best->wall_time_s,
                                                ref.wall_time_s, 100 * best->worst);
  for (const SpeedVsErrorRow& row : result.speed_vs_error)
    speed.push_back({{"name", row.name},
                     {"wall_time_s", row.wall_time_s},
                     {"particle_steps", row.particle_steps},
                     {"comparable", row.comparable},
                     {"error_mass_flow", row.error_mass_flow},
                     {"error_v_outlet", row.error_v_outlet},
                     {"error_t76", row.error_t76},
                     {"error_b_min_over_b", row.error_b_min},
                     {"worst_error", row.worst}});
  return {{"reference", study.speed_vs_error->reference},
          {"tolerance", study.speed_vs_error->tolerance},
          {"rows", speed},
          {"recommendation", result.recommendation}};
}

// The DEM work of every run this study uses (cached or not), from each run's summary.
double ParticleStepsIn(const std::string& runs_dir) {
  double particle_steps = 0;
  if (!fs::exists(runs_dir)) return 0;  // a study of shear tests only has no DEM runs
  for (const auto& e : fs::directory_iterator(runs_dir))
    if (fs::exists(e.path() / "summary.json"))
      particle_steps += ReadRunRecordIn(e.path().string()).particle_steps;
  return particle_steps;
}

}  // namespace

StudyResult RunStudy(const Study& study, const std::string& out_dir, bool progress) {
  const auto start = std::chrono::steady_clock::now();
  StudyRun run(study, out_dir, progress);
  StudyResult& result = run.result;
  const Discharges discharges = StartDischarges(run);
  WriteContactCurves(study, out_dir);
  std::future<std::vector<ShearTestCaseResult>> shear_tests = StartShearTests(run);
  const json bmin = RunOutletReduction(run, discharges);
  const std::vector<CachedRun>& runs = discharges.runs.get();
  for (std::size_t i = 0; i < discharges.cases.size(); ++i)
    result.cases.push_back(ReadCaseResult(*discharges.cases[i], discharges.scenes[i], runs[i].dir));
  const json fill_checks = RunFillChecks(run);

  // Eq. (1) predicted without a fit, where the case has an outlet reduction.
  json cases = json::array();
  for (std::size_t i = 0; i < discharges.cases.size(); ++i) {
    CaseResult& cr = result.cases[i];
    for (const BminResult& br : result.bmin)
      if (br.name == cr.name) PredictWithoutFit(cr, discharges.scenes[i], br);
    cases.push_back(CaseJson(*discharges.cases[i], discharges.scenes[i], cr));
  }
  const json speed = study.speed_vs_error ? SpeedVsError(study, result) : json();
  json shear = json::array();
  if (shear_tests.valid()) {
    result.shear_tests = shear_tests.get();
    for (const ShearTestCaseResult& r : result.shear_tests)
      shear.push_back(json::parse(ShearTestCaseJson(r)));
  }
  result.particle_steps = ParticleStepsIn(run.pool.runs_dir);
  result.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  json out = {{"study", study.name},
              {"study_file", study.source},
              {"scene", study.scene_path},
              {"cases", cases},
              {"bmin", bmin},
              {"dem_runs", result.dem_runs},
              {"cached_runs", result.cached_runs},
              {"wall_time_s", result.wall_time_s},
              {"jobs", study.jobs},
              {"threads", study.threads},
              {"seed_offset", study.seed_offset},
              {"engine", study.engine.name},
              {"particle_steps_in_run_folder", result.particle_steps},
              {"contact_curve", "contact_curve.csv"}};
  if (!fill_checks.empty()) out["fill_checks"] = fill_checks;
  if (study.shear_test) out["shear_tests"] = shear;
  if (study.shear_test && !study.shear_test->speed_vs_error_reference.empty())
    out["shear_speed_vs_error"] = json::parse(ShearSpeedVsErrorJson(CompareShearSettings(
        result.shear_tests, study.shear_test->settings, study.shear_test->speed_vs_error_reference,
        study.shear_test->procedure.pre_shear_stresses)));
  if (study.speed_vs_error) out["speed_vs_error"] = speed;
  WriteFileAtomically(out_dir + "/study.json", out.dump(2) + "\n");
  return result;
}

}  // namespace silo::studies
