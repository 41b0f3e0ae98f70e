#include "silo/analysis/flow_state.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "silo/core/error.hpp"

namespace silo::analysis {
namespace {

TEST(StationaryWindow, FindsThePlateauOfARiseAndEmptying) {
  // v = 0.4 tanh(t/0.05) + noise until t = 1 s, then the hopper empties (v -> 0). With a 10 %
  // band the plateau starts where 0.4 tanh(t/0.05) >= 0.36 (minus smoothing), about t = 0.074 s.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.004);
  std::vector<double> t, v;
  for (int i = 0; i <= 1200; ++i) {
    const double ti = i * 1e-3;
    t.push_back(ti);
    v.push_back((ti < 1.0 ? 0.4 * std::tanh(ti / 0.05) : 0.0) + noise(rng));
  }
  const StationaryWindow w = DetectStationaryWindow(t, v);
  ASSERT_TRUE(w.found) << w.reason;
  EXPECT_NEAR(w.t_start, 0.05 * std::atanh(0.9), 0.02);
  // The end is trimmed where the 5-sample moving average feels the drop: up to 3 samples early.
  EXPECT_NEAR(w.t_end, 1.0, 0.0035);
  EXPECT_NEAR(w.mean, 0.4, 0.01);
  // stddev is of the raw values (the header), not of the smoothed ones. Two oracles:
  // (a) the definition, evaluated here on the window's samples: the population sd about their
  //     mean. The detector centres on the smoothed series' mean, which differs from the raw mean
  //     only by the moving average's edge terms (~2 samples of noise over ~900: ~1e-5 m/s), so
  //     1e-3 relative is rounding plus that;
  // (b) the generator: sqrt(sigma_noise^2 + variance of the noise-free signal over the window),
  //     the signal's part because the window starts on the tanh rise. The estimate's sampling
  //     error is sd / sqrt(2 N) ~ 2.4 % for N ~ 900 samples: 8 % is over 3 of those. The 5-sample
  //     smoothed series would give a noise part of 0.004 / sqrt(5), about 20 % lower in total.
  ASSERT_GT(w.last, w.first + 500);
  const double n = double(w.last - w.first + 1);
  double raw_mean = 0, clean_mean = 0;
  for (std::size_t k = w.first; k <= w.last; ++k) {
    raw_mean += v[k] / n;
    clean_mean += 0.4 * std::tanh(t[k] / 0.05) / n;
  }
  double raw_var = 0, clean_var = 0;
  for (std::size_t k = w.first; k <= w.last; ++k) {
    raw_var += (v[k] - raw_mean) * (v[k] - raw_mean) / n;
    const double c = 0.4 * std::tanh(t[k] / 0.05) - clean_mean;
    clean_var += c * c / n;
  }
  EXPECT_NEAR(w.stddev / std::sqrt(raw_var), 1.0, 1e-3);
  EXPECT_NEAR(w.mean / raw_mean, 1.0, 1e-3);
  EXPECT_NEAR(w.stddev / std::sqrt(0.004 * 0.004 + clean_var), 1.0, 0.08)
      << "clean part " << std::sqrt(clean_var);
}

TEST(StationaryWindow, ReportsACurveThatNeverSettles) {
  std::vector<double> t, v;
  for (int i = 0; i < 200; ++i) {
    t.push_back(i * 0.01);
    v.push_back(0.1 + 0.002 * i);  // still accelerating
  }
  StationaryWindowOptions o;
  o.min_duration = 0.5;
  const StationaryWindow w = DetectStationaryWindow(t, v, o);
  EXPECT_FALSE(w.found);
  EXPECT_NE(w.reason.find("never settles"), std::string::npos);
  EXPECT_FALSE(DetectStationaryWindow(t, std::vector<double>(200, 0.0)).found);
}

TEST(NoFlowDetector, PaperCriterionNeedsTheFullHoldTime) {
  NoFlowDetector d(1e-3, 10.0);
  for (int i = 0; i <= 50; ++i) EXPECT_FALSE(d.Update(i * 0.1, 0.2));  // flowing
  EXPECT_FALSE(d.Update(6.0, 5e-4));                                   // drops below
  EXPECT_FALSE(d.Update(10.0, 5e-4));
  EXPECT_FALSE(d.Update(12.0, 0.1));  // a burst resets it
  EXPECT_FALSE(d.Update(13.0, 1e-4));
  EXPECT_FALSE(d.Update(22.9, 1e-4));
  EXPECT_TRUE(d.Update(23.0, 1e-4));
  EXPECT_DOUBLE_EQ(d.arched_at(), 13.0);
  EXPECT_THROW(NoFlowDetector(0.0, 1.0), InvalidParameters);
}

}  // namespace
}  // namespace silo::analysis
