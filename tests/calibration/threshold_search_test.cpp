// The k-section that locates where a monotone yes/no outcome switches (outlet reduction, arching
// cohesion), checked against outcomes with a known threshold.
#include "silo/calibration/threshold_search.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "silo/calibration/tomas_fit.hpp"

namespace silo::calibration {
namespace {

// Outcome true above x_star; counts the batches and evaluations.
struct Step {
  double x_star;
  int batches = 0, evaluations = 0;
  std::vector<bool> operator()(const std::vector<std::pair<std::size_t, double>>& xs) {
    ++batches;
    std::vector<bool> out;
    for (const auto& [i, x] : xs) {
      ++evaluations;
      out.push_back(x >= x_star);
    }
    return out;
  }
};

TEST(ThresholdSearch, BisectionHalvesTheBracketEachRoundAndKeepsTheThreshold) {
  Step step{0.37};
  std::vector<ThresholdBracket> b{{0.0, 1.0, true, {}, 0}};
  ThresholdSearchOptions o;
  o.rounds = 6;
  RefineThresholds(b, o, std::ref(step));
  EXPECT_LE(b[0].low, 0.37);
  EXPECT_GE(b[0].high, 0.37);
  EXPECT_DOUBLE_EQ(b[0].high - b[0].low, 1.0 / 64.0);  // exact: dyadic points
  EXPECT_EQ(step.evaluations, 6);
  EXPECT_EQ(b[0].points.size(), 6u);
  EXPECT_EQ(b[0].non_monotone, 0);
}

TEST(ThresholdSearch, TwoPointsPerRoundShrinkByThreeInOneBatchPerRound) {
  Step step{0.61};
  std::vector<ThresholdBracket> b{{0.0, 1.0, true, {}, 0}};
  ThresholdSearchOptions o;
  o.rounds = 4;
  o.points_per_round = 2;
  RefineThresholds(b, o, std::ref(step));
  EXPECT_NEAR(b[0].high - b[0].low, 1.0 / 81.0, 1e-12);
  EXPECT_LE(b[0].low, 0.61);
  EXPECT_GE(b[0].high, 0.61);
  EXPECT_EQ(step.batches, 4);
  EXPECT_EQ(step.evaluations, 8);
}

TEST(ThresholdSearch, LogScaleShrinksTheRatioAndTrueBelowIsHonoured) {
  // Outcome true below x_star (an outlet arches when narrower than b_min).
  const double x_star = 7.3e-3;
  auto below = [&](const std::vector<std::pair<std::size_t, double>>& xs) {
    std::vector<bool> out;
    for (const auto& p : xs) out.push_back(p.second < x_star);
    return out;
  };
  std::vector<ThresholdBracket> b{{4e-3, 20e-3, false, {}, 0}};
  ThresholdSearchOptions o;
  o.rounds = 5;
  o.log_scale = true;
  RefineThresholds(b, o, below);
  EXPECT_LE(b[0].low, x_star);
  EXPECT_GE(b[0].high, x_star);
  EXPECT_NEAR(std::log(b[0].high / b[0].low), std::log(5.0) / 32.0, 1e-12);
  EXPECT_NEAR(b[0].Estimate(true), std::sqrt(b[0].low * b[0].high), 1e-15);
}

TEST(ThresholdSearch, SeveralBracketsShareOneBatchPerRound) {
  int batches = 0;
  auto eval = [&](const std::vector<std::pair<std::size_t, double>>& xs) {
    ++batches;
    std::vector<bool> out;
    for (const auto& [i, x] : xs) out.push_back(x >= (i == 0 ? 0.2 : 0.8));
    return out;
  };
  std::vector<ThresholdBracket> b{{0.0, 1.0, true, {}, 0}, {0.0, 1.0, true, {}, 0}};
  ThresholdSearchOptions o;
  o.rounds = 5;
  RefineThresholds(b, o, eval);
  EXPECT_EQ(batches, 5);
  EXPECT_LE(b[0].low, 0.2);
  EXPECT_GE(b[0].high, 0.2);
  EXPECT_LE(b[1].low, 0.8);
  EXPECT_GE(b[1].high, 0.8);
}

TEST(ThresholdSearch, ANonMonotoneDrawIsCountedNotObeyed) {
  // True at and above 0.5 except a "false" draw at 0.75 (a random flow through an outlet that
  // usually arches): the first switch seen from the false end decides.
  auto eval = [](const std::vector<std::pair<std::size_t, double>>& xs) {
    std::vector<bool> out;
    for (const auto& p : xs) out.push_back(p.second >= 0.5 && std::abs(p.second - 0.75) > 1e-12);
    return out;
  };
  std::vector<ThresholdBracket> b{{0.0, 1.0, true, {}, 0}};
  ThresholdSearchOptions o;
  o.rounds = 1;
  o.points_per_round = 3;  // 0.25, 0.5, 0.75
  RefineThresholds(b, o, eval);
  EXPECT_DOUBLE_EQ(b[0].low, 0.25);
  EXPECT_DOUBLE_EQ(b[0].high, 0.5);
  EXPECT_EQ(b[0].non_monotone, 1);
}

TEST(ThresholdSearch, RejectsBadInput) {
  Step step{0.5};
  ThresholdSearchOptions o;
  std::vector<ThresholdBracket> inverted{{1.0, 0.0, true, {}, 0}};
  EXPECT_THROW(RefineThresholds(inverted, o, std::ref(step)), CalibrationError);
  o.log_scale = true;
  std::vector<ThresholdBracket> zero{{0.0, 1.0, true, {}, 0}};
  EXPECT_THROW(RefineThresholds(zero, o, std::ref(step)), CalibrationError);
  o.log_scale = false;
  o.points_per_round = 0;
  std::string message;
  EXPECT_FALSE(o.IsValid(&message));
  EXPECT_NE(message.find("points_per_round = 0"), std::string::npos);
  EXPECT_TRUE(ThresholdSearchOptions{}.IsValid(nullptr));
  std::vector<ThresholdBracket> ok{{0.0, 1.0, true, {}, 0}};
  o.points_per_round = 1;
  auto short_batch = [](const std::vector<std::pair<std::size_t, double>>&) {
    return std::vector<bool>{};
  };
  EXPECT_THROW(RefineThresholds(ok, o, short_batch), CalibrationError);
}

}  // namespace
}  // namespace silo::calibration
