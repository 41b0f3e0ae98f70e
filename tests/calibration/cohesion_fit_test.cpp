// The cohesion-energy-density fit on a cheap synthetic DEM stand-in: a known smooth function of k
// that mimics the paper's trends (t76 and b_min rising with k, v_st falling).
#include "silo/calibration/cohesion_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

namespace silo::calibration {
namespace {

CohesionRunResult StandIn(double k) {
  const double x = k / 1e6;
  CohesionRunResult r;
  r.k = k;
  r.t76 = 0.05 * (1.0 + 0.08 * x);
  r.b_min = 0.02 * (0.07 + 0.6 * x * x / (1.0 + x * x));  // stays below b
  r.v_st = 0.45 * std::sqrt(1.0 - r.b_min / 0.02) / (1.0 + 0.02 * x);
  r.mass_flow = 714.0 * 3.14159e-4 * r.v_st;
  return r;
}

CohesionTarget TargetAt(double k_true) {
  const CohesionRunResult t = StandIn(k_true);
  CohesionTarget target;
  target.t76 = t.t76;
  target.t76_sigma = 0.002;
  target.b_min = t.b_min;
  target.b_min_sigma = 0.0002;
  target.v_st = t.v_st;
  target.v_st_sigma = 0.005;
  return target;
}

TEST(CohesionFit, SurrogateRecoversKnownK) {
  int calls = 0;
  CohesionRunner runner = [&](double k) {
    ++calls;
    return StandIn(k);
  };
  const CohesionFitResult r = FitCohesionSurrogate(runner, TargetAt(1.7e6));
  // The quadratic surrogate in log k is not exact for the stand-in; the check run and refits
  // bring k within 3 % (the target's sigmas correspond to ~2 % in k).
  EXPECT_NEAR(r.k, 1.7e6, 0.03 * 1.7e6);
  EXPECT_LE(r.mismatch, 1.0);
  EXPECT_TRUE(r.within_budget);
  EXPECT_EQ(r.dem_runs, calls);
  EXPECT_LE(r.dem_runs, 12);
  std::cout << "[ runs   ] surrogate: " << r.dem_runs << " DEM runs, k = " << r.k << ", mismatch "
            << r.mismatch << "\n";
}

TEST(CohesionFit, DirectSearchRecoversKnownK) {
  int calls = 0;
  CohesionRunner runner = [&](double k) {
    ++calls;
    return StandIn(k);
  };
  CohesionFitOptions o;
  o.max_runs = 20;
  const CohesionFitResult r = FitCohesionDirect(runner, TargetAt(1.7e6), o);
  EXPECT_NEAR(r.k, 1.7e6, 0.02 * 1.7e6);  // k_tolerance 1 % bracket
  EXPECT_LT(r.mismatch, 0.1);
  EXPECT_EQ(r.dem_runs, calls);
  std::cout << "[ runs   ] direct: " << r.dem_runs << " DEM runs, k = " << r.k << ", mismatch "
            << r.mismatch << " (" << r.note << ")\n";
}

TEST(CohesionFit, BudgetIsHardAndRunsAreCached) {
  int calls = 0;
  CohesionRunner runner = [&](double k) {
    ++calls;
    return StandIn(k);
  };
  CohesionFitOptions o;
  o.max_runs = 5;
  const CohesionFitResult r = FitCohesionDirect(runner, TargetAt(1.7e6), o);
  EXPECT_LE(calls, 5);
  EXPECT_FALSE(r.within_budget);
  EXPECT_NE(r.note.find("budget"), std::string::npos);
  CachedCohesionRunner cached(runner, 2);
  const int before = calls;
  cached.Run(1e6);
  cached.Run(1e6);
  EXPECT_EQ(calls, before + 1);
  cached.Run(2e6);
  EXPECT_THROW(cached.Run(3e6), CalibrationError);
}

TEST(CohesionFit, TargetOutsideTheRangeIsSaid) {
  CohesionRunner runner = [](double k) { return StandIn(k); };
  CohesionFitOptions o;
  o.k_min = 0.1e6;
  o.k_max = 1.0e6;
  const CohesionFitResult r = FitCohesionDirect(runner, TargetAt(3e6), o);
  EXPECT_NE(r.note.find("widen"), std::string::npos) << r.note;
}

TEST(CohesionFit, ReplicatesAverageWithStandardErrors) {
  CohesionRunResult a, b, c;
  a.k = b.k = c.k = 5e4;
  a.mass_flow_bulk = 5e-3;
  b.mass_flow_bulk = 6e-3;
  c.mass_flow_bulk = 7e-3;
  a.t76 = 0.02;
  b.t76 = 0.04;
  c.arched = true;  // arched: no t76 of its own, b_min = b
  c.b_min = 0.008;
  const CohesionRunResult m = AverageReplicates({a, b, c});
  EXPECT_EQ(m.replicates, 3);
  EXPECT_EQ(m.arched_replicates, 1);
  EXPECT_FALSE(m.arched);
  EXPECT_DOUBLE_EQ(m.mass_flow_bulk, 6e-3);
  EXPECT_NEAR(m.mass_flow_bulk_stderr, 1e-3 / std::sqrt(3.0), 1e-15);  // sd 1e-3 over 3 runs
  EXPECT_DOUBLE_EQ(m.t76, 0.03);                                       // flowing runs only
  EXPECT_NEAR(m.t76_stderr, 0.01, 1e-15);
  EXPECT_NEAR(m.b_min, 0.008 / 3, 1e-15);
  b.k = 6e4;
  EXPECT_THROW(AverageReplicates({a, b}), CalibrationError);
  EXPECT_THROW(AverageReplicates({}), CalibrationError);
}

TEST(CohesionFit, CachePoolsReplicateScatterAndTargetWidensByIt) {
  // Two evaluations of three replicates with sample sd 1e-4 and 3e-4: pooled sd sqrt(5e-8).
  CohesionRunner runner = [](double k) {
    CohesionRunResult r;
    r.k = k;
    r.replicates = 3;
    r.mass_flow_bulk = 5e-3;
    r.mass_flow_bulk_stderr = (k < 1.5e4 ? 1e-4 : 3e-4) / std::sqrt(3.0);
    return r;
  };
  CachedCohesionRunner cached(runner, 5);
  EXPECT_NEAR(cached.Run(1e4).mass_flow_bulk_stderr, 1e-4 / std::sqrt(3.0),
              1e-18);  // one evaluation: itself
  cached.Run(2e4);
  const double pooled = std::sqrt(0.5 * (1e-8 + 9e-8));
  for (const auto& r : cached.History())
    EXPECT_NEAR(r.mass_flow_bulk_stderr, pooled / std::sqrt(3.0), 1e-15);
  CachedCohesionRunner unpooled(runner, 5, false);
  unpooled.Run(1e4);
  EXPECT_NEAR(unpooled.Run(2e4).mass_flow_bulk_stderr, 3e-4 / std::sqrt(3.0), 1e-18);

  CohesionTarget target;
  target.mass_flow_bulk = 5e-3;
  target.mass_flow_bulk_sigma = 1e-5;  // two or three curves can agree by chance
  EXPECT_EQ(target.WidenedBy(cached.History()).mass_flow_bulk_sigma, 1e-5);  // curves = 0: as given
  target.curves = 3;
  EXPECT_NEAR(target.WidenedBy(cached.History()).mass_flow_bulk_sigma, pooled / std::sqrt(3.0),
              1e-15);
  target.mass_flow_bulk_sigma = 1e-3;
  EXPECT_EQ(target.WidenedBy(cached.History()).mass_flow_bulk_sigma, 1e-3);  // never narrowed
}

TEST(CohesionFit, MismatchAddsRunScatterToTargetSigma) {
  CohesionTarget target;
  target.mass_flow_bulk = 5e-3;
  target.mass_flow_bulk_sigma = 3e-4;
  CohesionRunResult run;
  run.mass_flow_bulk = 5.5e-3;
  EXPECT_NEAR(target.Mismatch(run), std::pow(5e-4 / 3e-4, 2), 1e-12);
  run.mass_flow_bulk_stderr = 4e-4;  // combined sigma 5e-4
  EXPECT_NEAR(target.Mismatch(run), 1.0, 1e-12);
}

// A noisy stand-in with the size of the small hopper's response: the bulk rate falls
// quadratically in log k (so the surrogate can represent it and only noise limits the fit),
// each "DEM run" carries independent Gaussian scatter, and an evaluation averages three runs and
// reports the sample standard error of their mean, as the DEM runner does.
struct NoisyStandIn {
  double sd = 2.4e-4;  // per run [kg/s], ~4 % (the benchmark measured ~1.5 %: this is harder)
  int replicates = 3;
  std::uint64_t seed = 1;
  static double Rate(double k) {
    const double x = std::log(k / 2e4);
    return 6e-3 - 4e-4 * x - 1e-4 * x * x;
  }
  CohesionRunResult operator()(double k) const {
    std::mt19937_64 rng(seed * 1000003u + static_cast<std::uint64_t>(k));
    std::normal_distribution<double> noise(0.0, sd);
    std::vector<CohesionRunResult> runs;
    for (int i = 0; i < replicates; ++i) {
      CohesionRunResult r;
      r.k = k;
      r.mass_flow_bulk = Rate(k) + noise(rng);
      runs.push_back(r);
    }
    return AverageReplicates(runs);
  }
};

// Over seeded replicates (noisy runs, and a target averaged from three noisy curves at k_true =
// 60 kJ/m^3 whose sigma is their own sample standard error) the true k lies within the reported
// one-sigma interval (inverse prediction) in about 68 % of the cases and within two sigma in
// about 95 %. Accepted: 55-82 % and >= 88 % of 200 trials (binomial spread of 200 trials ~3 %;
// the interval is approximate for a curved surrogate). `pool` and `widen` switch the pooled run
// scatter and the target's widening by it.
void ExpectCoverage(bool pool, bool widen, int* one_out, int* two_out) {
  CohesionFitOptions o;
  o.k_min = 2e4;
  o.k_max = 1.2e5;
  o.max_runs = 12;
  o.k_tolerance = 0.05;
  o.pool_replicate_scatter = pool;
  const double k_true = 6e4;
  const int trials = 200;
  int one = 0, two = 0;
  double mean_sigma = 0;
  for (int s = 0; s < trials; ++s) {
    NoisyStandIn model;
    model.seed = 10 + s;
    NoisyStandIn target_model = model;
    target_model.seed = 100000 + s;
    const CohesionRunResult curves = target_model(k_true);
    CohesionTarget target;
    target.mass_flow_bulk = curves.mass_flow_bulk;
    target.mass_flow_bulk_sigma = curves.mass_flow_bulk_stderr;
    target.curves = widen ? 3 : 0;
    const CohesionFitResult r = FitCohesionSurrogate(model, target, o);
    ASSERT_GT(r.log_k_stderr, 0.0) << "k " << r.k << " " << r.note;
    ASSERT_LE(r.k_interval_2sigma[0], r.k_interval_1sigma[0]);
    ASSERT_GE(r.k_interval_2sigma[1], r.k_interval_1sigma[1]);
    one += r.k_interval_1sigma[0] <= k_true && k_true <= r.k_interval_1sigma[1] ? 1 : 0;
    two += r.k_interval_2sigma[0] <= k_true && k_true <= r.k_interval_2sigma[1] ? 1 : 0;
    mean_sigma += r.log_k_stderr / trials;
  }
  std::cout << "[ cover  ] pool " << pool << " widen " << widen << ": within 1 sigma " << one
            << ", 2 sigma " << two << " of " << trials << "; mean sigma(ln k) " << mean_sigma
            << "\n";
  *one_out = one;
  *two_out = two;
}

TEST(CohesionFit, SurrogateIntervalOfKHasItsCoverage) {
  int one = 0, two = 0;
  ExpectCoverage(true, true, &one, &two);
  EXPECT_GE(one, 0.55 * 200);
  EXPECT_LE(one, 0.82 * 200);
  EXPECT_GE(two, 0.88 * 200);
  // Without pooling and widening, standard errors from three replicates (two degrees of freedom)
  // make the intervals too narrow: the coverage this option exists to fix.
  int one_raw = 0, two_raw = 0;
  ExpectCoverage(false, false, &one_raw, &two_raw);
  EXPECT_LT(two_raw, two);
}

TEST(CohesionFit, RejectsEmptyTargetAndBadOptions) {
  CohesionRunner runner = [](double k) { return StandIn(k); };
  EXPECT_THROW(FitCohesionSurrogate(runner, CohesionTarget{}), InvalidParameters);
  CohesionFitOptions o;
  o.k_max = o.k_min;
  EXPECT_THROW(FitCohesionDirect(runner, TargetAt(1e6), o), InvalidParameters);
}

}  // namespace
}  // namespace silo::calibration
