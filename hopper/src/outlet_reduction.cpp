#include "silo/hopper/outlet_reduction.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "silo/calibration/threshold_search.hpp"
#include "silo/core/atomic_file.hpp"
#include "silo/core/units.hpp"
#include "silo/hopper/run_record.hpp"
#include "silo/hopper/scene_io.hpp"
#include "silo/hopper/scene_variants.hpp"

namespace silo::hopper {

BminSpec ReadBminSpec(const InputTable& b, bool with_cases) {
  BminSpec spec;
  if (with_cases) spec.cases = b.GetStringArray("cases");
  spec.lower_fraction = b.GetDouble("lower_fraction", spec.lower_fraction);
  if (!(spec.lower_fraction > 0 && spec.lower_fraction < 1))
    b.Fail("lower_fraction", "must be in (0, 1)");
  spec.iterations = static_cast<int>(b.GetInt("iterations", spec.iterations, 0, 20));
  spec.no_flow_hold = ReadQuantity(b, "no_flow_hold", Dimension::kTime, spec.no_flow_hold);
  spec.max_time = ReadQuantity(b, "max_time", Dimension::kTime, spec.max_time);
  if (!(spec.no_flow_hold > 0) || !(spec.max_time > spec.no_flow_hold))
    b.Fail("max_time", "must exceed no_flow_hold > 0 [s]");
  spec.fill_height_factor = b.GetDouble("fill_height_factor", spec.fill_height_factor);
  if (!(spec.fill_height_factor == 0 ||
        (spec.fill_height_factor >= 0.5 && spec.fill_height_factor <= 50)))
    b.Fail("fill_height_factor", "must be 0 (the case's fill) or in [0.5, 50] outlet widths");
  spec.log_scale = b.GetChoice("scale", {"linear", "log"}, "linear") == "log";
  spec.seed_from_previous = b.GetBool("seed_from_previous", spec.seed_from_previous);
  // 0: the study's jobs when seeded, else one per case
  spec.points_per_round =
      static_cast<int>(b.GetInt("points_per_round", spec.points_per_round, 0, 16));
  // Replicate fills (issue 33).
  spec.seeds = static_cast<int>(b.GetInt("seeds", 0, 0, 1000));
  spec.max_seeds = static_cast<int>(b.GetInt("max_seeds", spec.seeds, 0, 1000));
  spec.max_runs = static_cast<int>(b.GetInt("max_runs", 0, 0, 100000));
  const bool replicates = spec.seeds > 0;
  auto only_with_seeds = [&](const char* key) {
    if (b.Has(key) && !replicates) b.Fail(key, "only with seeds >= 1 (replicate fills)");
  };
  for (const char* key :
       {"max_seeds", "max_runs", "model", "confidence", "exposure", "cap", "undecided",
        "undecided_fraction", "undecided_rate", "replay_holds", "replay_windows"})
    only_with_seeds(key);
  if (replicates && spec.max_seeds < spec.seeds) b.Fail("max_seeds", "must be >= seeds");
  if (replicates && spec.seed_from_previous)
    b.Fail("seed_from_previous",
           "not with seeds: a replicate reduction starts every case at its "
           "smallest outlet or at its bmin_start");
  if (replicates && !(spec.fill_height_factor > 0))
    b.Fail("seeds",
           "replicate fills need a short fill (fill_height_factor > 0): a flowed run is "
           "one that emptied half of it");
  spec.model = calibration::ArchingModelNamed(
      b.GetChoice("model", {"logistic", "probit", "rate"}, "logistic"));
  spec.confidence = b.GetDouble("confidence", spec.confidence);
  if (!(spec.confidence > 0.5 && spec.confidence < 1)) b.Fail("confidence", "must be in (0.5, 1)");
  spec.exposure = b.GetDouble("exposure", 0.0);
  if (spec.model == calibration::ArchingModel::kRate && !(spec.exposure >= 1))
    b.Fail("exposure", "the rate model needs the grains N* (>= 1) at which b50 is stated");
  if (!(spec.exposure >= 0 && std::isfinite(spec.exposure))) b.Fail("exposure", "must be >= 0");
  spec.cap = ReadQuantity(b, "cap", Dimension::kTime, 0.0);
  if (b.Has("cap") && !(spec.cap >= spec.max_time))
    b.Fail("cap", "must be >= max_time [s]: undecided runs go on up to the cap");
  spec.undecided =
      UndecidedRuleNamed(b.GetChoice("undecided", {"fraction", "rate", "flowed"}, "fraction"));
  spec.undecided_fraction = b.GetDouble("undecided_fraction", spec.undecided_fraction);
  if (!(spec.undecided_fraction > 0 && spec.undecided_fraction < 1))
    b.Fail("undecided_fraction", "must be in (0, 1)");
  spec.undecided_rate = b.GetDouble("undecided_rate", spec.undecided_rate);
  if (!(spec.undecided_rate > 0 && spec.undecided_rate < 1))
    b.Fail("undecided_rate", "must be in (0, 1)");
  spec.replay_holds = b.GetDoubleArray("replay_holds");
  for (double h : spec.replay_holds)
    if (!(h > 0 && h <= spec.no_flow_hold))
      b.Fail("replay_holds",
             fmt::format("{} s: each must be in (0, no_flow_hold = {} s]", h, spec.no_flow_hold));
  spec.replay_windows = b.GetDoubleArray("replay_windows");
  for (double w : spec.replay_windows)
    if (!(w > 0 && w <= spec.RunTime()))
      b.Fail("replay_windows",
             fmt::format("{} s: each must be > 0 and at most the cap {} s (a window no longer "
                         "than a hold is skipped)",
                         w, spec.RunTime()));
  return spec;
}

double SmallestOutlet(const HopperScene& scene, const BminSpec& spec) {
  return std::max(spec.lower_fraction * scene.geometry.outlet_diameter,
                  2.05 * scene.particles.diameter_max);
}

VerdictRule VerdictRuleOf(const HopperScene& scene, const BminSpec& spec) {
  VerdictRule rule;
  rule.window = spec.RunTime();
  rule.no_flow_hold = spec.no_flow_hold;
  rule.no_flow_velocity = scene.discharge.no_flow_velocity;
  rule.empty_fraction = 0.5;  // OutletReductionScene's short-fill end
  rule.undecided = spec.undecided;
  rule.undecided_fraction = spec.undecided_fraction;
  rule.undecided_rate = spec.undecided_rate;
  return rule;
}

HopperScene OutletReductionScene(const HopperScene& scene, double outlet, const BminSpec& spec,
                                 int replicate) {
  HopperScene s = WithOutlet(scene, outlet);
  s.discharge.max_time = spec.RunTime();
  s.discharge.no_flow_hold = spec.no_flow_hold;
  if (spec.fill_height_factor > 0) {
    s.fill.count = 0;
    s.fill.height = std::min(spec.fill_height_factor * outlet,
                             s.geometry.cone_height + s.geometry.cylinder_height);
    // It flows once half the fill has left; it arches on the no-flow criterion.
    s.discharge.end = DischargeEnd::kEmpty;
    s.discharge.empty_fraction = 0.5;
  } else {
    s.discharge.end = DischargeEnd::kStationary;
    s.discharge.stationary_duration = 0.5 * spec.max_time;
  }
  s.output.snapshot_interval = 0.0;
  s.output.field_times.clear();
  s.name = fmt::format("{}_b{:.4g}mm", scene.name, 1e3 * outlet);
  if (replicate > 0) {
    s.fill.seed = scene.fill.seed + std::uint64_t(replicate);
    s.name += fmt::format("_s{}", s.fill.seed);
  }
  return s;
}

bool ArchedInRun(const std::string& dir) {
  const RunRecord r = ReadRunRecordIn(dir);
  return r.arched || r.discharged_mass < 0.1 * r.initial_mass;
}

namespace {

struct CaseState {
  ReductionCase input;
  BminResult result;
  calibration::ThresholdBracket bracket;
  bool open = false;    // bracketed, to be refined
  double seed_low = 0;  // > 0: the arching end was taken from the previous case
};

void CloseFromBracket(CaseState& c, const BminSpec& spec) {
  BminResult& br = c.result;
  const double b0 = br.outlet_diameter;
  br.arches_at = c.bracket.low;
  br.flows_at = c.bracket.high;
  br.bracket_low = br.arches_at / b0;
  br.bracket_high = br.flows_at / b0;
  br.b_min_over_b = c.bracket.Estimate(spec.log_scale) / b0;
  br.non_monotone = c.bracket.non_monotone;
}

std::string Describe(const BminResult& br) {
  return fmt::format("arches at {:.4g} m, flows at {:.4g} m", br.arches_at, br.flows_at);
}

// Runs the batch; records each outcome in its case's runs.
std::vector<bool> RunBatch(const std::vector<std::pair<CaseState*, double>>& todo,
                           const BminSpec& spec, const ArchingBatch& run) {
  std::vector<HopperScene> scenes;
  for (const auto& [c, b] : todo) scenes.push_back(OutletReductionScene(c->input.scene, b, spec));
  const std::vector<bool> arched = scenes.empty() ? std::vector<bool>{} : run(scenes);
  for (std::size_t i = 0; i < todo.size(); ++i)
    todo[i].first->result.runs.emplace_back(todo[i].second, arched[i]);
  return arched;
}

double Smallest(const CaseState& c, const BminSpec& spec) {
  return SmallestOutlet(c.input.scene, spec);
}

void SetArchesAtFull(CaseState& c) {
  BminResult& br = c.result;
  c.open = false;
  br.flows_at = br.arches_at = br.outlet_diameter;
  br.b_min_over_b = br.bracket_low = br.bracket_high = 1.0;
  br.note = "arches at the full outlet: b_min/b >= 1" +
            (c.input.known_because.empty() ? std::string() : " (" + c.input.known_because + ")");
}

// A bracket that ends at the full outlet means every outlet tried arched: the full outlet's own
// outcome decides (known, asked for, or run).
void CheckFullOutlet(CaseState& c, const BminSpec& spec, const ArchingBatch& run) {
  const double b0 = c.result.outlet_diameter;
  if (c.result.flows_at < b0) return;
  if (!c.input.arches_at_full && c.input.full_outcome)
    if (const auto known = c.input.full_outcome()) {
      c.input.arches_at_full = known->first;
      c.input.known_because = known->second;
    }
  bool arches = c.input.arches_at_full.value_or(false);
  if (!c.input.arches_at_full) arches = RunBatch({{&c, b0}}, spec, run).at(0);
  if (arches) SetArchesAtFull(c);
}

// The end check of an unseeded case: the smallest outlet (the full one only if it decides, see
// CheckFullOutlet).
void Bracket(std::vector<CaseState*> cases, const BminSpec& spec, const ArchingBatch& run) {
  std::vector<std::pair<CaseState*, double>> todo;
  for (CaseState* c : cases)
    if (!c->input.arches_at_full.value_or(false)) todo.emplace_back(c, Smallest(*c, spec));
  const std::vector<bool> arched = RunBatch(todo, spec, run);
  for (CaseState* c : cases) {
    BminResult& br = c->result;
    const double b0 = br.outlet_diameter, smallest = Smallest(*c, spec);
    if (c->input.arches_at_full.value_or(false)) {
      SetArchesAtFull(*c);
      continue;
    }
    bool low = true;
    for (std::size_t i = 0; i < todo.size(); ++i)
      if (todo[i].first == c) low = arched[i];
    if (!low) {
      br.flows_at = smallest;
      br.bracket_high = smallest / b0;
      br.b_min_over_b = 0.5 * br.bracket_high;
      br.note = fmt::format(
          "still flows at the smallest outlet tried ({:.3g} m, > 2 particle diameters): "
          "b_min/b < {:.3g}",
          smallest, br.bracket_high);
    } else {
      c->open = true;
      c->bracket.low = smallest;
      c->bracket.high = b0;
      c->bracket.true_above = false;  // arches below the threshold
    }
  }
}

void Refine(std::vector<CaseState*> open, const BminSpec& spec, int points, int rounds,
            const ArchingBatch& run) {
  if (open.empty()) return;
  std::vector<calibration::ThresholdBracket> brackets;
  for (CaseState* c : open) brackets.push_back(c->bracket);
  calibration::ThresholdSearchOptions search;
  search.rounds = rounds;
  search.points_per_round = points;
  search.log_scale = spec.log_scale;
  calibration::RefineThresholds(brackets, search,
                                [&](const std::vector<std::pair<std::size_t, double>>& xs) {
                                  std::vector<std::pair<CaseState*, double>> todo;
                                  for (const auto& [i, b] : xs) todo.emplace_back(open[i], b);
                                  return RunBatch(todo, spec, run);
                                });
  for (std::size_t i = 0; i < open.size(); ++i) {
    open[i]->bracket = brackets[i];
    CloseFromBracket(*open[i], spec);
    open[i]->result.note = fmt::format(
        "{} {} rounds of {} point(s){}{}: {}", spec.log_scale ? "log-bisection," : "bisection,",
        rounds, points, open[i]->seed_low > 0 ? ", arching end from the previous case" : "",
        open[i]->result.non_monotone > 0
            ? fmt::format(", {} non-monotone outcomes", open[i]->result.non_monotone)
            : "",
        Describe(open[i]->result));
    CheckFullOutlet(*open[i], spec, run);
  }
}

// Rounds of k-section that shrink [low, high] to at most `width` (a ratio on a log scale).
int RoundsFor(double low, double high, double width, int points, bool log_scale) {
  const double now = log_scale ? std::log(high / low) : high - low;
  const double target = log_scale ? std::log(width) : width;
  if (!(target > 0) || now <= target) return 0;
  return static_cast<int>(std::ceil(std::log(now / target) / std::log(double(points + 1)) - 1e-9));
}

// A case after the previous one (lower cohesion) with the bracket [a, f].
void RunSeeded(CaseState& c, const BminResult& previous, double width, const BminSpec& spec,
               int points, const ArchingBatch& run) {
  BminResult& br = c.result;
  const double b0 = br.outlet_diameter;
  const double a = previous.arches_at, f = previous.flows_at;
  if (c.input.arches_at_full.value_or(false)) {
    SetArchesAtFull(c);
    return;
  }
  const bool at_f = f < b0 && RunBatch({{&c, f}}, spec, run).at(0);  // an untested f = b0 flows
  c.seed_low = a;
  c.bracket.true_above = false;
  if (!at_f) {  // still flows where the previous case flowed: the same bracket
    c.bracket.low = a;
    c.bracket.high = f;
    CloseFromBracket(c, spec);
    br.note = fmt::format(
        "the previous case's bracket holds (flows at its flowing outlet; arches at its arching "
        "outlet by monotonicity in k): {}",
        Describe(br));
    return;
  }
  c.bracket.low = f;  // arches at f: b_min lies in [f, b0]
  c.bracket.high = b0;
  c.bracket.points.emplace_back(f, true);
  c.open = true;
  Refine({&c}, spec, points, RoundsFor(f, b0, width, points, spec.log_scale), run);
}

}  // namespace

std::vector<BminResult> ReduceOutlets(const std::vector<ReductionCase>& inputs,
                                      const BminSpec& spec, int points_per_round,
                                      const ArchingBatch& run) {
  std::vector<CaseState> cases(inputs.size());
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    cases[i].input = inputs[i];
    cases[i].result.name = inputs[i].name;
    cases[i].result.outlet_diameter = inputs[i].scene.geometry.outlet_diameter;
  }
  if (spec.seed_from_previous) {
    const BminResult* previous = nullptr;
    double width = 0;  // the first bracketed case's width: what later cases refine to
    for (CaseState& c : cases) {
      const bool seeded = previous != nullptr && previous->arches_at > 0 &&
                          previous->flows_at > previous->arches_at;
      if (seeded) {
        RunSeeded(c, *previous, width, spec, points_per_round, run);
      } else {
        Bracket({&c}, spec, run);
        Refine(c.open ? std::vector<CaseState*>{&c} : std::vector<CaseState*>{}, spec,
               points_per_round, spec.iterations, run);
        if (c.open)
          width = spec.log_scale ? c.bracket.high / c.bracket.low : c.bracket.high - c.bracket.low;
      }
      previous = &c.result;
    }
  } else {
    std::vector<CaseState*> all;
    for (CaseState& c : cases) all.push_back(&c);
    Bracket(all, spec, run);
    std::vector<CaseState*> open;
    for (CaseState* c : all)
      if (c->open) open.push_back(c);
    Refine(open, spec, points_per_round, spec.iterations, run);
  }
  std::vector<BminResult> out;
  for (const CaseState& c : cases) out.push_back(c.result);
  return out;
}

}  // namespace silo::hopper
