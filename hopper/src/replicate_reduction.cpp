// The outlet reduction with replicate fills (issue 33): see outlet_reduction.hpp.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "silo/calibration/replicate_design.hpp"
#include "silo/core/error.hpp"
#include "silo/hopper/outlet_reduction.hpp"
#include "silo/hopper/run_record.hpp"

namespace silo::hopper {

namespace {

using calibration::ArchingCurve;
using calibration::ArchingObservation;

struct SeedCase {
  ReductionCase input;
  BminResult result;
  double smallest = 0;
  int seeds = 0, max_seeds = 0, max_runs = 0;  ///< the spec's, or the case's own
  bool done = false;
  /// Outlets tried: b' -> replicates run there (seeds base + 0 .. n - 1).
  std::map<double, int> seeds_at;
};

calibration::ArchingFitOptions FitOptions(const BminSpec& spec) {
  calibration::ArchingFitOptions o;
  o.model = spec.model;
  o.confidence = spec.confidence;
  o.exposure = spec.exposure;
  return o;
}

std::vector<ArchingObservation> Observations(const std::vector<BminResult::Outcome>& outcomes,
                                             const std::vector<RunVerdict>& verdicts) {
  std::vector<ArchingObservation> obs;
  for (std::size_t i = 0; i < outcomes.size(); ++i)
    obs.push_back({outcomes[i].outlet, verdicts[i].arched, verdicts[i].grains});
  return obs;
}

ArchingCurve Fit(const SeedCase& c, const BminSpec& spec) {
  std::vector<RunVerdict> v;
  for (const auto& o : c.result.outcomes) v.push_back(o.verdict);
  return calibration::FitArchingCurve(Observations(c.result.outcomes, v), FitOptions(spec));
}

// Verdict counts per outlet tried: (runs, arches).
calibration::ReplicateTally Tally(const SeedCase& c) {
  calibration::ReplicateTally t;
  for (const auto& o : c.result.outcomes) {
    auto& [n, a] = t[o.outlet];
    ++n;
    a += o.verdict.arched ? 1 : 0;
  }
  return t;
}

calibration::ReplicateDesignOptions DesignOf(const SeedCase& c, int points) {
  calibration::ReplicateDesignOptions o;
  o.seeds = c.seeds;
  o.max_seeds = std::max(c.max_seeds, c.seeds);
  o.points = points;
  o.min_x = c.smallest;
  o.max_x = c.result.outlet_diameter;
  return o;
}

// Replicates of (case, outlet) to run this round.
struct Request {
  SeedCase* c;
  double outlet;
  int replicate;
};

void Plan(SeedCase& c, const calibration::PlannedRuns& p, std::vector<Request>& todo) {
  for (int r = 0; r < p.count; ++r) todo.push_back({&c, p.x, p.first + r});
  c.seeds_at[p.x] = p.first + p.count;
}

void RunRequests(const std::vector<Request>& todo, const BminSpec& spec, const RunDirBatch& run) {
  if (todo.empty()) return;
  std::vector<HopperScene> scenes;
  for (const Request& r : todo)
    scenes.push_back(OutletReductionScene(r.c->input.scene, r.outlet, spec, r.replicate));
  const std::vector<std::string> dirs = run(scenes);
  if (dirs.size() != todo.size())
    throw Error(
        fmt::format("outlet reduction: {} runs asked, {} returned", todo.size(), dirs.size()));
  for (std::size_t i = 0; i < todo.size(); ++i) {
    SeedCase& c = *todo[i].c;
    const VerdictRule rule = VerdictRuleOf(c.input.scene, spec);
    BminResult::Outcome o;
    o.outlet = todo[i].outlet;
    o.seed = scenes[i].fill.seed;
    o.run_dir = dirs[i];
    o.verdict = ReplayVerdict(dirs[i], scenes[i], rule);
    const RunRecord record = ReadRunRecordIn(dirs[i]);
    o.particle_steps = record.Work();
    // The replay with the run's own settings must give the run's own end (a check of the replay).
    const bool record_emptied = record.end_reason.rfind("hopper empty", 0) == 0;
    if (record.arched != (o.verdict.outcome == RunOutcome::kArched) ||
        (record_emptied && o.verdict.outcome != RunOutcome::kFlowed))
      throw Error(fmt::format("{}: the replayed outcome '{}' contradicts the run's end '{}'{}",
                              dirs[i], OutcomeName(o.verdict.outcome), record.end_reason,
                              record.arched ? " (arched)" : ""));
    VerdictRule at_max = rule;
    at_max.window = spec.max_time;
    o.at_max_time = ReplayVerdict(dirs[i], scenes[i], at_max).outcome;
    c.result.outcomes.push_back(o);
  }
}

int RunsOf(const SeedCase& c) {
  int n = 0;
  for (const auto& [b, k] : c.seeds_at) n += k;
  return n;
}

void Close(SeedCase& c, const BminSpec& spec) {
  BminResult& br = c.result;
  const double b0 = br.outlet_diameter;
  const ArchingCurve curve = Fit(c, spec);
  br.probability = curve;
  br.verdict_rule = VerdictRuleOf(c.input.scene, spec).Describe();
  const auto tally = Tally(c);
  br.seeds_min = 1 << 30;
  br.seeds_max = 0;
  for (const auto& [b, na] : tally) {
    br.seeds_min = std::min(br.seeds_min, na.first);
    br.seeds_max = std::max(br.seeds_max, na.first);
  }
  if (tally.empty()) br.seeds_min = 0;
  br.particle_steps = 0;
  for (const auto& o : br.outcomes) {
    br.particle_steps += o.particle_steps;
    br.runs.emplace_back(o.outlet, o.verdict.arched);
  }
  const auto [low, high] = calibration::ReplicateGap(tally, b0);
  br.arches_at = low;
  br.flows_at = high;
  br.bracket_low = low / b0;
  br.bracket_high = high / b0;
  if (curve.fitted) {
    br.b_min_over_b = curve.b50 / b0;
    br.note = fmt::format(
        "b50 {:.4g} m [{:.4g}, {:.4g}] ({:.0f} % interval), {} model, {} runs "
        "at {} outlets: {}",
        curve.b50, curve.b50_low, curve.b50_high, 100 * curve.confidence,
        calibration::ArchingModelName(curve.model), br.outcomes.size(), tally.size(), curve.note);
  } else if (curve.arches == 0) {
    br.b_min_over_b = 0.5 * c.smallest / b0;
    br.bracket_low = 0;
    br.bracket_high = c.smallest / b0;
    br.note = fmt::format(
        "no run arched, down to the smallest outlet tried ({:.3g} m, > 2 "
        "particle diameters): b50/b < {:.3g}",
        c.smallest, c.smallest / b0);
  } else {
    br.b_min_over_b = br.bracket_low = br.bracket_high = 1.0;
    br.note = "every run arched, the full outlet's included: b50/b >= 1";
  }
  // The same runs under other holds and windows (by default the window max_time, where the
  // runs would have stopped without the cap).
  std::vector<double> holds = spec.replay_holds, windows = spec.replay_windows;
  if (holds.empty()) holds = {spec.no_flow_hold};
  if (windows.empty() && spec.RunTime() > spec.max_time) windows = {spec.max_time, spec.RunTime()};
  if (windows.empty()) windows = {spec.RunTime()};
  if (holds.size() * windows.size() <= 1) return;
  for (double hold : holds)
    for (double window : windows) {
      if (!(window > hold)) continue;
      VerdictRule rule = VerdictRuleOf(c.input.scene, spec);
      rule.no_flow_hold = hold;
      rule.window = window;
      std::vector<RunVerdict> verdicts;
      int undecided = 0;
      for (const auto& o : br.outcomes) {
        const HopperScene s = OutletReductionScene(c.input.scene, o.outlet, spec,
                                                   int(o.seed - c.input.scene.fill.seed));
        verdicts.push_back(ReplayVerdict(o.run_dir, s, rule));
        undecided += verdicts.back().outcome == RunOutcome::kUndecided ? 1 : 0;
      }
      br.sensitivity.push_back(
          {hold, window,
           calibration::FitArchingCurve(Observations(br.outcomes, verdicts), FitOptions(spec)),
           undecided});
    }
}

}  // namespace

std::vector<BminResult> ReduceOutletsWithSeeds(const std::vector<ReductionCase>& inputs,
                                               const BminSpec& spec, int points_per_round,
                                               const RunDirBatch& run) {
  if (spec.seeds < 1) throw Error("ReduceOutletsWithSeeds: seeds must be >= 1");
  const int points = std::max(1, points_per_round);
  std::vector<SeedCase> cases(inputs.size());
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    cases[i].input = inputs[i];
    cases[i].result.name = inputs[i].name;
    cases[i].result.outlet_diameter = inputs[i].scene.geometry.outlet_diameter;
    cases[i].smallest = SmallestOutlet(inputs[i].scene, spec);
    cases[i].seeds = inputs[i].seeds > 0 ? inputs[i].seeds : spec.seeds;
    cases[i].max_seeds =
        inputs[i].seeds > 0 ? std::max(inputs[i].seeds, inputs[i].max_seeds) : spec.max_seeds;
    cases[i].max_runs = inputs[i].max_runs > 0 ? inputs[i].max_runs : spec.max_runs;
  }
  // Round 0: the smallest outlet of every case, or its start outlets.
  std::vector<Request> todo;
  for (SeedCase& c : cases) {
    if (c.input.arches_at_full.value_or(false)) {  // known to arch at the full outlet
      c.done = true;
      continue;
    }
    const calibration::ReplicateDesignOptions design = DesignOf(c, points);
    if (c.input.start_outlets.empty())
      Plan(c, calibration::PlanAt({}, c.smallest, c.seeds, design), todo);
    else
      for (double b : c.input.start_outlets)
        Plan(c,
             calibration::PlanAt(Tally(c), std::clamp(b, c.smallest, c.result.outlet_diameter),
                                 c.seeds, design),
             todo);
  }
  RunRequests(todo, spec, run);
  // Refinement rounds.
  for (int round = 0; round < spec.iterations; ++round) {
    todo.clear();
    for (SeedCase& c : cases) {
      if (!c.done && c.seeds_at.count(c.smallest) && Tally(c).begin()->second.second == 0)
        c.done = true;  // still flows at the smallest outlet: b50 lies below it
      if (c.done) continue;
      if (c.max_runs > 0 && RunsOf(c) >= c.max_runs) continue;
      int left = c.max_runs > 0 ? c.max_runs - RunsOf(c) : std::numeric_limits<int>::max();
      for (auto p : calibration::PlanReplicateRound(Tally(c), Fit(c, spec), DesignOf(c, points))) {
        p.count = std::min(p.count, left);  // the budget is a hard cap: the plan's order counts
        left -= p.count;
        if (p.count > 0) Plan(c, p, todo);
      }
    }
    if (todo.empty()) break;
    RunRequests(todo, spec, run);
  }
  // A case with no flowing run: its full outlet decides (b50 inside the outlets, or >= b).
  todo.clear();
  for (SeedCase& c : cases) {
    if (c.done) continue;
    bool any_flow = false;
    for (const auto& o : c.result.outcomes) any_flow = any_flow || !o.verdict.arched;
    if (!any_flow)
      Plan(c,
           calibration::PlanAt(Tally(c), c.result.outlet_diameter, c.seeds, DesignOf(c, points),
                               false),
           todo);
  }
  RunRequests(todo, spec, run);
  std::vector<BminResult> out;
  for (SeedCase& c : cases) {
    if (c.input.arches_at_full.value_or(false) && c.result.outcomes.empty()) {
      BminResult& br = c.result;
      br.b_min_over_b = br.bracket_low = br.bracket_high = 1.0;
      br.flows_at = br.arches_at = br.outlet_diameter;
      br.note = "arches at the full outlet: b_min/b >= 1 (" + c.input.known_because + ")";
      out.push_back(br);
      continue;
    }
    Close(c, spec);
    out.push_back(c.result);
  }
  return out;
}

}  // namespace silo::hopper
