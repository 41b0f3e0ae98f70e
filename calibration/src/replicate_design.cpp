#include "silo/calibration/replicate_design.hpp"

#include <algorithm>
#include <cmath>

namespace silo::calibration {

std::pair<double, double> ReplicateGap(const ReplicateTally& tally, double max_x) {
  double low = 0, high = max_x;
  for (const auto& [x, na] : tally) {
    if (na.second == na.first) low = std::max(low, x);
    if (na.second == 0) high = std::min(high, x);
  }
  return {low, high};
}

PlannedRuns PlanAt(const ReplicateTally& tally, double x, int count,
                   const ReplicateDesignOptions& o, bool snap) {
  if (snap)
    for (const auto& [tried, na] : tally)
      if (std::abs(std::log(x / tried)) < o.same_x) x = tried;
  const auto it = tally.find(x);
  const int n = it == tally.end() ? 0 : it->second.first;
  return {x, n, std::max(0, std::min(count, std::max(o.max_seeds, o.seeds) - n))};
}

namespace {

// Adds `p` to the plan, merging with a plan at the same x; the tally counts what is planned.
void Add(std::vector<PlannedRuns>& plan, ReplicateTally& planned, const PlannedRuns& p) {
  if (p.count <= 0) return;
  for (PlannedRuns& q : plan)
    if (q.x == p.x) {
      q.count += p.count;
      planned[p.x].first += p.count;
      return;
    }
  plan.push_back(p);
  planned[p.x].first += p.count;
}

}  // namespace

std::vector<PlannedRuns> PlanReplicateRound(const ReplicateTally& tally, const ArchingCurve& curve,
                                            const ReplicateDesignOptions& o) {
  std::vector<PlannedRuns> plan;
  ReplicateTally planned = tally;  // what is run or planned, for the caps
  const int limit = std::max(o.max_seeds, o.seeds);
  if (o.max_seeds > o.seeds)
    for (const auto& [x, na] : tally)
      if (na.second > 0 && na.second < na.first) Add(plan, planned, PlanAt(planned, x, o.seeds, o));
  auto saturated = [&](double x) {
    for (const auto& [tried, na] : planned)
      if (std::abs(std::log(x / tried)) < o.same_x && na.first >= limit) return true;
    return false;
  };
  std::vector<double> xs;
  const double spread =
      tally.empty() ? 0.0 : std::log(tally.rbegin()->first / tally.begin()->first);
  if (curve.fitted && !curve.separated && (curve.interval_open_low || curve.interval_open_high)) {
    // The data do not close the interval (e.g. mixed verdicts at one outlet only: s is not
    // identified): step outwards from the outlets tried by their spread (at least 0.1 in ln x)
    // rather than to the open interval's far ends.
    const double step = std::max(spread, 0.1);
    xs.push_back(std::max(o.min_x, tally.begin()->first * std::exp(-step)));
    if (o.points > 1) xs.push_back(std::min(o.max_x, tally.rbegin()->first * std::exp(step)));
  } else if (curve.fitted && !curve.separated) {
    std::vector<double> candidates;
    for (int j = 1; j <= o.points; ++j)
      candidates.push_back(curve.OutletAtProbability(double(o.points + 1 - j) / (o.points + 1)));
    for (double x : {curve.b50, curve.b50_low, curve.b50_high}) candidates.push_back(x);
    for (double x : candidates) {
      x = std::clamp(x, o.min_x, o.max_x);
      if (int(xs.size()) < o.points && !saturated(x)) xs.push_back(x);
    }
  } else {
    const auto [low, high] = ReplicateGap(tally, o.max_x);
    // The spread of the x tried so far: a start around a guess (two x or more) is widened by
    // steps of it downwards while nowhere has every replicate arched (a doubling bracket: each
    // round's steps add to the spread). Upwards the gap to max_x, which is assumed not to arch,
    // is k-sectioned as before: an upward doubling lowered the interval's coverage on the model
    // hopper (tests/hopper/replicate_reduction_test.cpp: 13 of 20 instead of 18).
    const bool expand = spread > 0.05;
    if (!(low > 0) && expand) {
      for (int j = 1; j <= o.points; ++j)
        xs.push_back(std::max(o.min_x, tally.begin()->first * std::exp(-spread * j)));
    } else if (!(low > 0)) {  // nowhere has every replicate arched yet: the smallest x
      if (!tally.count(o.min_x)) xs.push_back(o.min_x);
    } else if (high > low) {
      for (int j = 1; j <= o.points; ++j)
        xs.push_back(
            std::clamp(low * std::pow(high / low, double(j) / (o.points + 1)), o.min_x, o.max_x));
    }
  }
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
  for (double x : xs) Add(plan, planned, PlanAt(planned, x, o.seeds, o));
  return plan;
}

}  // namespace silo::calibration
