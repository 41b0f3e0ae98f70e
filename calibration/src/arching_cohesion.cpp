#include "silo/calibration/arching_cohesion.hpp"

#include <fmt/format.h>

#include <cmath>

#include "silo/calibration/tomas_fit.hpp"  // CalibrationError

namespace silo::calibration {

bool ArchingTarget::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (!(b_min_over_b > 0 && b_min_over_b < 1))
    return fail(fmt::format("b_min_over_b = {}: must be in (0, 1)", b_min_over_b));
  if (!(halfwidth >= 0 && b_min_over_b - halfwidth > 0 && b_min_over_b + halfwidth < 1))
    return fail(fmt::format(
        "halfwidth = {}: must be >= 0 with b_min_over_b +- halfwidth inside (0, 1)", halfwidth));
  return true;
}

bool ArchingCohesionOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (!(k_min > 0 && std::isfinite(k_min)))
    return fail(fmt::format("k_min = {}: must be > 0 [J/m^3]", k_min));
  if (!(k_max > k_min && std::isfinite(k_max)))
    return fail(fmt::format("k_max = {}: must be > k_min [J/m^3]", k_max));
  return search.IsValid(error);
}

ArchingCohesionResult CalibrateCohesionToArching(const ArchingTarget& target,
                                                 const ArchingCohesionOptions& options,
                                                 const ArchingOutcome& arches) {
  std::string message;
  if (!target.IsValid(&message)) throw CalibrationError("arching target: " + message);
  if (!options.IsValid(&message)) throw CalibrationError("arching calibration: " + message);
  ArchingCohesionResult r;
  std::vector<double> fractions{target.b_min_over_b};
  if (target.halfwidth > 0)
    fractions = {target.b_min_over_b - target.halfwidth, target.b_min_over_b,
                 target.b_min_over_b + target.halfwidth};
  const std::size_t target_index = fractions.size() == 1 ? 0 : 1;

  // Both ends of the k range at every outlet, in one batch.
  std::vector<std::pair<double, double>> ends;
  for (double f : fractions) {
    ends.emplace_back(options.k_min, f);
    ends.emplace_back(options.k_max, f);
  }
  const std::vector<bool> at_ends = arches(ends);
  if (at_ends.size() != ends.size())
    throw CalibrationError("arching calibration: wrong number of outcomes");
  r.dem_runs += int(ends.size());
  for (std::size_t i = 0; i < fractions.size(); ++i) {
    ArchingThreshold th;
    th.outlet_fraction = fractions[i];
    th.bracket.low = options.k_min;
    th.bracket.high = options.k_max;
    th.bracket.true_above = true;
    th.bracket.points = {{options.k_min, at_ends[2 * i]}, {options.k_max, at_ends[2 * i + 1]}};
    if (at_ends[2 * i]) {
      th.note = fmt::format("arches already at k_min = {:.4g} J/m^3", options.k_min);
    } else if (!at_ends[2 * i + 1]) {
      th.note = fmt::format("still flows at k_max = {:.4g} J/m^3", options.k_max);
    } else {
      th.bracketed = true;
    }
    r.thresholds.push_back(th);
  }
  const ArchingThreshold& t = r.thresholds[target_index];
  if (!t.bracketed)
    throw CalibrationError(
        fmt::format("arching calibration: the outlet {:.3g} b {}: widen [k_min, k_max]",
                    t.outlet_fraction, t.note));

  // Refine all bracketed thresholds together (one batch per round).
  std::vector<ThresholdBracket> brackets;
  std::vector<std::size_t> which;
  for (std::size_t i = 0; i < r.thresholds.size(); ++i)
    if (r.thresholds[i].bracketed) {
      brackets.push_back(r.thresholds[i].bracket);
      which.push_back(i);
    }
  ThresholdSearchOptions search = options.search;
  search.log_scale = true;
  RefineThresholds(brackets, search, [&](const std::vector<std::pair<std::size_t, double>>& batch) {
    std::vector<std::pair<double, double>> runs;
    for (const auto& [i, k] : batch) runs.emplace_back(k, r.thresholds[which[i]].outlet_fraction);
    r.dem_runs += int(runs.size());
    return arches(runs);
  });
  for (std::size_t j = 0; j < which.size(); ++j) {
    r.thresholds[which[j]].bracket = brackets[j];
    r.non_monotone += brackets[j].non_monotone;
  }

  const ArchingThreshold& target_th = r.thresholds[target_index];
  r.k = target_th.bracket.Estimate(true);
  const ArchingThreshold& lo = r.thresholds.front();
  const ArchingThreshold& hi = r.thresholds.back();
  // Outer ends; an unbracketed side runs to the range end.
  r.k_low = lo.bracketed ? lo.bracket.low : options.k_min;
  r.k_high = hi.bracketed ? hi.bracket.high : options.k_max;
  r.k_low = std::min(r.k_low, target_th.bracket.low);
  r.k_high = std::max(r.k_high, target_th.bracket.high);
  r.interval_reaches_range_end = !lo.bracketed || !hi.bracketed;
  r.note = fmt::format(
      "b_min/b = {:.3g} +- {:.3g}: k = {:.4g} J/m^3 in [{:.4g}, {:.4g}] from {} outcomes{}",
      target.b_min_over_b, target.halfwidth, r.k, r.k_low, r.k_high, r.dem_runs,
      r.non_monotone > 0 ? fmt::format(" ({} non-monotone)", r.non_monotone) : "");
  return r;
}

}  // namespace silo::calibration
