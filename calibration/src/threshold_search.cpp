#include "silo/calibration/threshold_search.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "silo/calibration/tomas_fit.hpp"  // CalibrationError

namespace silo::calibration {

double ThresholdBracket::Estimate(bool log_scale) const {
  return log_scale ? std::sqrt(low * high) : 0.5 * (low + high);
}

bool ThresholdSearchOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (rounds < 0 || rounds > 60)
    return fail(fmt::format("rounds = {}: must be in [0, 60]", rounds));
  if (points_per_round < 1 || points_per_round > 64)
    return fail(fmt::format("points_per_round = {}: must be in [1, 64]", points_per_round));
  return true;
}

std::vector<double> InteriorPoints(double low, double high, const ThresholdSearchOptions& options) {
  std::vector<double> x;
  const int n = options.points_per_round;
  for (int i = 1; i <= n; ++i) {
    const double f = double(i) / double(n + 1);
    x.push_back(options.log_scale ? std::exp(std::log(low) + f * (std::log(high) - std::log(low)))
                                  : low + f * (high - low));
  }
  return x;
}

namespace {

// The new bracket from the round's outcomes at increasing x inside (low, high). Walking from the
// "false" end, the first true outcome closes the bracket; outcomes beyond it that disagree are
// counted, not obeyed (a single random draw must not widen what earlier rounds established).
void Update(ThresholdBracket& b, const std::vector<double>& x, const std::vector<bool>& outcome) {
  std::vector<std::pair<double, bool>> pts;
  for (std::size_t i = 0; i < x.size(); ++i) pts.emplace_back(x[i], outcome[i]);
  if (!b.true_above) {  // walk from the high ("false") end downwards
    std::reverse(pts.begin(), pts.end());
  }
  std::size_t first_true = pts.size();
  for (std::size_t i = 0; i < pts.size(); ++i)
    if (pts[i].second) {
      first_true = i;
      break;
    }
  for (std::size_t i = first_true; i < pts.size(); ++i)
    if (!pts[i].second) ++b.non_monotone;
  // Bracket ends: the last false before first_true and the first true (or the old ends).
  double false_end = b.true_above ? b.low : b.high;
  double true_end = b.true_above ? b.high : b.low;
  if (first_true > 0) false_end = pts[first_true - 1].first;
  if (first_true < pts.size()) true_end = pts[first_true].first;
  b.low = std::min(false_end, true_end);
  b.high = std::max(false_end, true_end);
}

}  // namespace

void RefineThresholds(std::vector<ThresholdBracket>& brackets,
                      const ThresholdSearchOptions& options, const BatchOutcome& evaluate) {
  std::string message;
  if (!options.IsValid(&message)) throw CalibrationError("RefineThresholds: " + message);
  for (const auto& b : brackets) {
    if (!(b.low < b.high) || !std::isfinite(b.low) || !std::isfinite(b.high))
      throw CalibrationError(
          fmt::format("RefineThresholds: bracket [{}, {}] must satisfy low < high", b.low, b.high));
    if (options.log_scale && !(b.low > 0))
      throw CalibrationError(
          fmt::format("RefineThresholds: log scale needs low > 0, got {}", b.low));
  }
  for (int round = 0; round < options.rounds; ++round) {
    std::vector<std::pair<std::size_t, double>> batch;
    std::vector<std::vector<double>> xs(brackets.size());
    for (std::size_t i = 0; i < brackets.size(); ++i) {
      xs[i] = InteriorPoints(brackets[i].low, brackets[i].high, options);
      for (double x : xs[i]) batch.emplace_back(i, x);
    }
    const std::vector<bool> outcome = evaluate(batch);
    if (outcome.size() != batch.size())
      throw CalibrationError(fmt::format("RefineThresholds: {} outcomes for a batch of {}",
                                         outcome.size(), batch.size()));
    std::size_t at = 0;
    for (std::size_t i = 0; i < brackets.size(); ++i) {
      std::vector<bool> mine(outcome.begin() + long(at), outcome.begin() + long(at + xs[i].size()));
      for (std::size_t j = 0; j < xs[i].size(); ++j)
        brackets[i].points.emplace_back(xs[i][j], mine[j]);
      Update(brackets[i], xs[i], mine);
      at += xs[i].size();
    }
  }
}

}  // namespace silo::calibration
