#include "silo/hopper/outlet_verdict.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "silo/core/csv.hpp"
#include "silo/core/error.hpp"
#include "silo/hopper/run_record.hpp"

namespace silo::hopper {

std::string OutcomeName(RunOutcome outcome) {
  switch (outcome) {
    case RunOutcome::kArched:
      return "arched";
    case RunOutcome::kFlowed:
      return "flowed";
    case RunOutcome::kUndecided:
      break;
  }
  return "undecided";
}

UndecidedRule UndecidedRuleNamed(const std::string& name) {
  if (name == "fraction") return UndecidedRule::kFraction;
  if (name == "rate") return UndecidedRule::kRate;
  if (name == "flowed") return UndecidedRule::kFlowed;
  throw InvalidParameters("undecided rule \"" + name + "\": use fraction, rate or flowed");
}

std::string UndecidedRuleName(UndecidedRule rule) {
  switch (rule) {
    case UndecidedRule::kFraction:
      return "fraction";
    case UndecidedRule::kRate:
      return "rate";
    case UndecidedRule::kFlowed:
      break;
  }
  return "flowed";
}

std::string VerdictRule::Describe() const {
  std::string undecided_text;
  switch (undecided) {
    case UndecidedRule::kFraction:
      undecided_text =
          fmt::format("arched if less than {:.3g} % of the fill left", 100 * undecided_fraction);
      break;
    case UndecidedRule::kRate:
      undecided_text = fmt::format(
          "arched if the mass flow of its last quarter is below {:.3g} x that of its first",
          undecided_rate);
      break;
    case UndecidedRule::kFlowed:
      undecided_text = "counted as flowed";
      break;
  }
  return fmt::format(
      "arched: mean axial velocity below {:.3g} mm/s for {:.3g} s; flowed: {:.3g} % of the fill "
      "left; undecided at {:.3g} s: {}",
      1e3 * no_flow_velocity, no_flow_hold, 100 * (1 - empty_fraction), window, undecided_text);
}

namespace {

// The no-flow detector of analysis/flow_state.hpp, replayed (same comparisons, same order).
struct NoFlowReplay {
  double v_critical = 0, hold = 0;
  bool below = false;  // the velocity is below v_critical since below_since
  double below_since = 0;
  bool arched = false;
  void Update(double t, double v) {
    if (arched) return;
    if (std::abs(v) < v_critical) {
      if (!below) below_since = t;
      below = true;
      if (t - below_since >= hold) arched = true;
    } else {
      below = false;
    }
  }
};

// Discharged mass at time t (the last sample at or before t; 0 before the first).
double DischargedAt(const std::vector<double>& t, const std::vector<double>& m, double at) {
  double out = 0;
  for (std::size_t i = 0; i < t.size() && t[i] <= at + 1e-12; ++i) out = m[i];
  return out;
}

}  // namespace

RunVerdict ReplayVerdict(const std::string& run_dir, const HopperScene& scene,
                         const VerdictRule& rule) {
  const auto& d = scene.discharge;
  if (!(rule.window > 0) || rule.window > d.max_time * (1 + 1e-9))
    throw InvalidParameters(fmt::format(
        "verdict window {:.4g} s: must be > 0 and at most the run's max_time {:.4g} s (the run "
        "stopped there)",
        rule.window, d.max_time));
  if (!(rule.no_flow_hold > 0) || rule.no_flow_hold > d.no_flow_hold * (1 + 1e-9))
    throw InvalidParameters(
        fmt::format("verdict hold {:.4g} s: must be > 0 and at most the run's no_flow_hold "
                    "{:.4g} s (a longer hold would have run on after the run stopped)",
                    rule.no_flow_hold, d.no_flow_hold));
  if (rule.empty_fraction != d.empty_fraction || rule.no_flow_velocity != d.no_flow_velocity)
    throw InvalidParameters(fmt::format(
        "verdict empty_fraction {} and no_flow_velocity {} m/s must be the run's ({}, {})",
        rule.empty_fraction, rule.no_flow_velocity, d.empty_fraction, d.no_flow_velocity));
  const RunRecord record = ReadRunRecordIn(run_dir);
  const std::string path = run_dir + "/timeseries.csv";
  const CsvTable ts = CsvTable::Read(path);
  const auto t = ts.ColumnValues("t", path), v = ts.ColumnValues("v_mean_axial", path),
             left = ts.ColumnValues("particles_left", path),
             out = ts.ColumnValues("discharged_mass", path);
  const double n0 = double(record.particles);
  if (!(n0 > 0) || !(record.initial_mass > 0))
    throw InputError(InputLocation{run_dir + "/summary.json", 0}, "particles", "",
                     "a finished run with particles and an initial mass is needed for a verdict");
  const double grain_mass = record.initial_mass / n0;
  const double interval = t.size() >= 2 ? t[1] - t[0] : scene.output.timeseries_interval;

  RunVerdict verdict;
  auto decide = [&](RunOutcome outcome, double time, double discharged) {
    verdict.outcome = outcome;
    verdict.time = time;
    verdict.grains = std::round(discharged / grain_mass);
    verdict.discharged_fraction = discharged / record.initial_mass;
  };
  NoFlowReplay no_flow;
  no_flow.v_critical = rule.no_flow_velocity;
  no_flow.hold = rule.no_flow_hold;
  bool decided = false;
  for (std::size_t i = 0; i < t.size() && !decided; ++i) {
    if (!std::isfinite(t[i]) || !std::isfinite(v[i]) || !std::isfinite(left[i]) ||
        !std::isfinite(out[i]))
      throw InputError(InputLocation{path, int(i) + 2}, "t", fmt::format("{}", t[i]),
                       "a non-finite value in the time series");
    if (left[i] >= d.empty_fraction * n0) no_flow.Update(t[i], v[i]);
    // After each sample: an arch or an emptied half counts before the end of the window when
    // they fall on the window's last sample (the run itself checks max_time first,
    // DischargeMeasurement::EndCondition, but records the arch: summary.json's `arched`).
    if (no_flow.arched) {
      decide(RunOutcome::kArched, t[i], out[i]);
      decided = true;
    } else if (left[i] < d.empty_fraction * n0) {
      decide(RunOutcome::kFlowed, t[i], out[i]);
      decided = true;
    } else if (t[i] >= rule.window - 0.5 * interval) {
      decide(RunOutcome::kUndecided, rule.window, out[i]);
      decided = true;
    }
  }
  if (!decided)  // the series ended first: only possible for a series cut short
    throw InputError(InputLocation{path, int(t.size()) + 1}, "t",
                     t.empty() ? "" : fmt::format("{}", t.back()),
                     fmt::format("the time series ends before the run's outcome (window {:.4g} s)",
                                 rule.window));
  switch (verdict.outcome) {
    case RunOutcome::kArched:
      verdict.arched = true;
      break;
    case RunOutcome::kFlowed:
      verdict.arched = false;
      break;
    case RunOutcome::kUndecided:
      switch (rule.undecided) {
        case UndecidedRule::kFraction:
          verdict.arched = verdict.discharged_fraction < rule.undecided_fraction;
          break;
        case UndecidedRule::kRate: {
          const double q = 0.25 * rule.window;
          const double early = DischargedAt(t, out, q);
          const double late = DischargedAt(t, out, rule.window) - DischargedAt(t, out, 3 * q);
          verdict.arched = late < rule.undecided_rate * early;
          break;
        }
        case UndecidedRule::kFlowed:
          verdict.arched = false;
          break;
      }
      break;
  }
  return verdict;
}

}  // namespace silo::hopper
