// P(arch | b') by maximum likelihood (issue 33): interval coverage on synthetic hoppers with a
// known curve, point estimates, separated and one-sided data, validation, the curve's inverse
// functions, and the optimised fit checked against a brute-force reference on a tiny case.
#include "silo/calibration/arching_probability.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "silo/calibration/tomas_fit.hpp"  // CalibrationError

namespace silo::calibration {
namespace {

constexpr double kB50 = 10e-3;   // true b50 [m]
constexpr double kScale = 0.08;  // true s [-]
constexpr double kNMax = 1000;   // rate model: grains each run is observed for, = N* [-]
constexpr double kChi2At90 = 2.7055434540954146;  // (Phi^-1(0.95))^2
const double kLn2 = std::log(2.0);

// Uniform in [0, 1) from the top 53 bits: mt19937_64's output is fixed by the standard, this
// mapping too (std::uniform_real_distribution is not), so the counts below are reproducible.
struct Uniform {
  std::mt19937_64 engine;
  explicit Uniform(std::uint64_t seed) : engine(seed) {}
  double operator()() { return double(engine() >> 11) * 0x1.0p-53; }
};

// The true curves, written independently of the library's ProbabilityOfArch.
double TrueArchProbability(ArchingModel model, double outlet) {
  const double z = (std::log(outlet) - std::log(kB50)) / kScale;
  if (model == ArchingModel::kLogistic) return 1 / (1 + std::exp(z));
  return 0.5 * std::erfc(z / std::sqrt(2.0));  // probit
}
double TrueRate(double outlet) {  // lambda [1/grain]
  return kLn2 / kNMax * std::exp((std::log(kB50) - std::log(outlet)) / kScale);
}

std::vector<double> LogSpaced(double lo, double hi, int n) {
  std::vector<double> b;
  for (int i = 0; i < n; ++i) b.push_back(lo * std::pow(hi / lo, double(i) / double(n - 1)));
  return b;
}

// One synthetic outlet reduction: `seeds` fills at each of `outlets` log-spaced outlets over
// [b50/1.4, b50*1.4]. Rate model: grains passed before the first clog are geometric,
// P(N >= n) = exp(-lambda n), observed for kNMax grains (censored there).
std::vector<ArchingObservation> Synthetic(ArchingModel model, int outlets, int seeds, Uniform& u) {
  std::vector<ArchingObservation> obs;
  for (double b : LogSpaced(kB50 / 1.4, kB50 * 1.4, outlets))
    for (int k = 0; k < seeds; ++k) {
      if (model != ArchingModel::kRate) {
        obs.push_back({b, u() < TrueArchProbability(model, b), 0});
        continue;
      }
      const double n = std::floor(-std::log(1 - u()) / TrueRate(b));
      obs.push_back(n < kNMax ? ArchingObservation{b, true, n}
                              : ArchingObservation{b, false, kNMax});
    }
  return obs;
}

// --- Reference: plain formulas and grids, no Ceres, no golden section ------------------------

double ReferenceLogLikelihood(ArchingModel model, const std::vector<ArchingObservation>& obs,
                              double mu, double s, double exposure, bool firth = false) {
  double l = 0;
  if (firth) {  // 0.5 ln det of the Fisher information in (a, b), eta = a + b ln b'
    double s0 = 0, s1 = 0, s2 = 0;
    for (const auto& o : obs) {
      const double x = std::log(o.outlet), z = (x - mu) / s;
      double w;
      if (model == ArchingModel::kLogistic) {
        const double p = 1 / (1 + std::exp(z));
        w = p * (1 - p);
      } else {
        const double phi = std::exp(-0.5 * z * z) / std::sqrt(2 * M_PI);
        w = phi * phi / (0.25 * std::erfc(z / std::sqrt(2.0)) * std::erfc(-z / std::sqrt(2.0)));
      }
      s0 += w;
      s1 += w * x;
      s2 += w * x * x;
    }
    l += 0.5 * std::log(s0 * s2 - s1 * s1);
  }
  for (const auto& o : obs) {
    const double z = (std::log(o.outlet) - mu) / s;
    if (model == ArchingModel::kLogistic) {
      const double p = 1 / (1 + std::exp(z));
      l += std::log(o.arched ? p : 1 - p);
    } else if (model == ArchingModel::kProbit) {
      l += std::log(0.5 * std::erfc((o.arched ? z : -z) / std::sqrt(2.0)));
    } else {
      const double lambda = kLn2 / exposure * std::exp(-z);
      l += -lambda * o.grains + (o.arched ? std::log(1 - std::exp(-lambda)) : 0.0);
    }
  }
  return l;
}

// max over a grid of n + 1 values of ln s in [ln min_scale, ln 1e3]; n = 200000 is a step of
// 7e-5, whose shortfall (~ curvature * step^2) is far below 1e-3.
double ReferenceProfile(ArchingModel model, const std::vector<ArchingObservation>& obs, double mu,
                        double min_scale, double exposure, int n = 200000, bool firth = false) {
  double best = -std::numeric_limits<double>::infinity();
  for (int i = 0; i <= n; ++i) {
    const double ls = std::log(min_scale) + (std::log(1e3) - std::log(min_scale)) * i / n;
    best = std::max(best, ReferenceLogLikelihood(model, obs, mu, std::exp(ls), exposure, firth));
  }
  return best;
}

ArchingFitOptions OptionsFor(ArchingModel model) {
  ArchingFitOptions o;
  o.model = model;
  o.exposure = kNMax;
  return o;
}

// Counts the replications whose interval holds the true b50, and checks each one against the
// definition: the brute-force profile deficit at the true mu is <= chi2 where the interval holds
// it and >= chi2 where it does not (1e-3: the root's bisection and the 4000-point grid's
// shortfall, ~1e-4, are below it). So a count below 90 is the likelihood-ratio interval's own
// small-sample coverage, not a fitting error.
int CoveredOutOf100(ArchingModel model, bool bias_reduction = true) {
  Uniform u(20250733);
  int covered = 0;
  for (int r = 0; r < 100; ++r) {
    const auto obs = Synthetic(model, 7, 6, u);
    ArchingFitOptions o = OptionsFor(model);
    o.bias_reduction = bias_reduction;
    const bool firth = bias_reduction && model != ArchingModel::kRate;
    const ArchingCurve c = FitArchingCurve(obs, o);
    const bool inside = c.fitted && c.b50_low <= kB50 && kB50 <= c.b50_high;
    covered += inside ? 1 : 0;
    if (!c.fitted || c.separated) continue;  // separated: the gap, not the deficit, decides
    const double deficit =
        2 * (c.log_likelihood -
             ReferenceProfile(model, obs, std::log(kB50), o.min_scale, o.exposure, 4000, firth));
    if (inside)
      EXPECT_LE(deficit, kChi2At90 + 1e-3) << "replication " << r;
    else
      EXPECT_GE(deficit, kChi2At90 - 1e-3) << "replication " << r;
  }
  std::printf("[ coverage ] %s%s: true b50 inside the 90 %% interval in %d of 100\n",
              ArchingModelName(model).c_str(),
              bias_reduction && model != ArchingModel::kRate ? " (bias-reduced)" : "", covered);
  return covered;
}

// Acceptance criterion of issue 33: >= 85 of 100 (binomial sd 3 about a nominal 90). The fixed
// seed makes the count reproducible. Measured with the default bias-reduced (Firth) likelihood:
// logistic 92, probit 91 of 100. The plain likelihood: logistic 91, probit 81 (over 2000
// replications, seed 12345: 88.0 % and 83.6 %): the shortfall is the plain likelihood ratio's
// small-sample behaviour with 42 binary runs (CoveredOutOf100 checks each interval exactly).
TEST(ArchingProbability, LogisticIntervalCoversTheTrueB50) {
  EXPECT_GE(CoveredOutOf100(ArchingModel::kLogistic), 85);
  EXPECT_GE(CoveredOutOf100(ArchingModel::kLogistic, false), 85);
}
// The plain probit at s = 0.08 is steep for this design: often only the outlet at b50 itself has
// mixed outcomes, and there the likelihood ratio of binomial(6, 1/2) rejects 0, 1, 5 or 6 arches
// out of 6 (2.91 > 2.71), probability 14/64 = 22 %. Its coverage is 83.6 % (2000 replications),
// so its bound is 78 (~1.5 sd below); Firth's penalty restores 91.
TEST(ArchingProbability, ProbitIntervalCoversTheTrueB50) {
  EXPECT_GE(CoveredOutOf100(ArchingModel::kProbit), 85);
  EXPECT_GE(CoveredOutOf100(ArchingModel::kProbit, false), 78);
}
TEST(ArchingProbability, RateIntervalCoversTheTrueB50WithCensoredRuns) {
  EXPECT_GE(CoveredOutOf100(ArchingModel::kRate), 85);
}

// 40 seeds at 9 outlets (360 runs): the Fisher information gives sd(ln b50) ~ s / sqrt(37) =
// 1.3 % and sd(s)/s ~ 10 % for the logistic (less for the rate model, whose grain counts carry
// more); 5 % and 25 % are ~4 and ~2.5 sd.
TEST(ArchingProbability, ManyRunsRecoverB50AndScale) {
  for (auto model : {ArchingModel::kLogistic, ArchingModel::kProbit, ArchingModel::kRate}) {
    SCOPED_TRACE(ArchingModelName(model));
    Uniform u(77);
    const ArchingCurve c = FitArchingCurve(Synthetic(model, 9, 40, u), OptionsFor(model));
    ASSERT_TRUE(c.fitted);
    EXPECT_FALSE(c.separated);
    EXPECT_NEAR(c.b50 / kB50, 1.0, 0.05);
    EXPECT_NEAR(c.scale / kScale, 1.0, 0.25);
    EXPECT_LT(c.b50_low, c.b50);
    EXPECT_GT(c.b50_high, c.b50);
    EXPECT_LT(c.b90, c.b50);
    EXPECT_GT(c.b10, c.b50);
    EXPECT_EQ(c.observations, 360);
  }
}

std::vector<ArchingObservation> SeparatedRuns(double arch_grains) {
  std::vector<ArchingObservation> obs;
  for (int k = 0; k < 3; ++k)  // 3 seeds: the profile alone (s >= min_scale) ends inside the gap
    for (double b : {8e-3, 9e-3, 11e-3, 12e-3})
      obs.push_back({b, b < 10e-3, b < 10e-3 ? arch_grains : kNMax});
  return obs;
}

TEST(ArchingProbability, SeparatedDataGiveTheGapMidpointAndAnIntervalHoldingTheGap) {
  for (auto model : {ArchingModel::kLogistic, ArchingModel::kProbit, ArchingModel::kRate}) {
    for (bool bias_reduction : {false, true}) {
      SCOPED_TRACE(ArchingModelName(model) + (bias_reduction ? " bias-reduced" : " plain"));
      ArchingFitOptions o = OptionsFor(model);
      o.bias_reduction = bias_reduction;
      const ArchingCurve c = FitArchingCurve(SeparatedRuns(0), o);
      ASSERT_TRUE(c.fitted);
      EXPECT_TRUE(c.separated);
      if (bias_reduction && model != ArchingModel::kRate) {
        // Firth's fit is finite: b50 inside the gap (near its middle by symmetry), s > its bound
        EXPECT_GT(c.b50, 9e-3);
        EXPECT_LT(c.b50, 11e-3);
        EXPECT_GT(c.scale, 10 * o.min_scale);
      } else {
        EXPECT_NEAR(c.b50, std::sqrt(9e-3 * 11e-3), 1e-15);  // rounding of exp(ln) only
      }
      EXPECT_DOUBLE_EQ(c.gap_low, 9e-3);
      EXPECT_DOUBLE_EQ(c.gap_high, 11e-3);
      EXPECT_LE(c.b50_low, 9e-3);
      EXPECT_GE(c.b50_high, 11e-3);
      EXPECT_NE(c.note.find("every seed agrees at every outlet"), std::string::npos) << c.note;
    }
  }
}

// Runs that arched after N > 0 grains bound lambda, so for the rate model ordered outcomes are
// not degenerate: an ordinary fit with b50 near the gap.
TEST(ArchingProbability, RateModelArchesAfterGrainsAreNotSeparated) {
  const ArchingCurve c = FitArchingCurve(SeparatedRuns(200), OptionsFor(ArchingModel::kRate));
  ASSERT_TRUE(c.fitted);
  EXPECT_FALSE(c.separated);
  EXPECT_GT(c.b50, 8e-3);
  EXPECT_LT(c.b50, 12e-3);
}

TEST(ArchingProbability, OneSidedDataAreNotFittedAndSaySo) {
  std::vector<ArchingObservation> all{{8e-3, true, 0}, {9e-3, true, 0}};
  ArchingCurve c = FitArchingCurve(all, {});
  EXPECT_FALSE(c.fitted);
  EXPECT_EQ(c.b50, 0);
  EXPECT_NE(c.note.find("every run arched"), std::string::npos) << c.note;
  EXPECT_NE(c.note.find("0.009"), std::string::npos) << c.note;
  std::vector<ArchingObservation> none{{8e-3, false, 0}, {9e-3, false, 0}};
  c = FitArchingCurve(none, {});
  EXPECT_FALSE(c.fitted);
  EXPECT_NE(c.note.find("no run arched"), std::string::npos) << c.note;
  EXPECT_EQ(c.arches, 0);
  EXPECT_EQ(c.observations, 2);
}

// Mixed outcomes at a single outlet: s is not identified. The fit must not crash, b50 is that
// outlet (at s = min_scale), and the flat profile leaves both ends open.
TEST(ArchingProbability, OneOutletWithMixedOutcomesFitsAtTheScaleBound) {
  std::vector<ArchingObservation> obs{{1e-2, true, 0}, {1e-2, false, 0}, {1e-2, false, 0}};
  const ArchingCurve c = FitArchingCurve(obs, {});
  ASSERT_TRUE(c.fitted);
  EXPECT_NEAR(c.b50 / 1e-2, 1.0, 0.01);  // mu = x - s ln 2 with s = 1e-3
  EXPECT_TRUE(c.interval_open_low);
  EXPECT_TRUE(c.interval_open_high);
  EXPECT_NE(c.note.find("not identified"), std::string::npos) << c.note;
}

TEST(ArchingProbability, InvalidInputThrowsNamingTheValue) {
  const std::vector<ArchingObservation> good{{8e-3, true, 0}, {12e-3, false, 100}};
  EXPECT_THROW(FitArchingCurve({}, {}), CalibrationError);
  for (double bad : {0.0, -1e-3, std::nan(""), std::numeric_limits<double>::infinity()}) {
    auto obs = good;
    obs[1].outlet = bad;
    EXPECT_THROW(FitArchingCurve(obs, {}), CalibrationError) << bad;
  }
  for (double bad : {-1.0, std::nan("")}) {
    auto obs = good;
    obs[0].grains = bad;
    EXPECT_THROW(FitArchingCurve(obs, {}), CalibrationError) << bad;
  }
  try {
    auto obs = good;
    obs[1].outlet = -0.5;
    FitArchingCurve(obs, {});
    ADD_FAILURE() << "no throw";
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("observation 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("-0.5"), std::string::npos) << e.what();
  }
  for (double confidence : {0.0, 1.0, std::nan("")}) {
    ArchingFitOptions o;
    o.confidence = confidence;
    EXPECT_THROW(FitArchingCurve(good, o), CalibrationError) << confidence;
  }
  ArchingFitOptions o;
  o.min_scale = 0;
  EXPECT_THROW(FitArchingCurve(good, o), CalibrationError);
  o = {};
  o.model = ArchingModel::kRate;  // exposure 0
  EXPECT_THROW(FitArchingCurve(good, o), CalibrationError);
  o.exposure = kNMax;
  EXPECT_NO_THROW(FitArchingCurve(good, o));  // grains 0 on an arch: it arched at once
  auto no_grains = good;  // every count 0 with a censored run: the counts are missing
  no_grains[1].grains = 0;
  EXPECT_THROW(FitArchingCurve(no_grains, o), CalibrationError);
  no_grains.push_back({9e-3, true, 30});  // one censored run with 0 grains: no information
  EXPECT_NO_THROW(FitArchingCurve(no_grains, o));
  EXPECT_THROW(ArchingModelNamed("logit"), CalibrationError);
  for (auto m : {ArchingModel::kLogistic, ArchingModel::kProbit, ArchingModel::kRate})
    EXPECT_EQ(ArchingModelNamed(ArchingModelName(m)), m);
}

ArchingCurve KnownCurve(ArchingModel model) {
  ArchingCurve c;
  c.model = model;
  c.location = std::log(kB50);
  c.scale = kScale;
  c.exposure = kNMax;
  return c;
}

// The closed forms invert each other; 1e-9 relative leaves room for the rounding of exp/log and
// of GSL's inverse normal (~1e-15) amplified by dP/db near the tails of the range used.
TEST(ArchingProbability, ProbabilityAndQuantileAreInverse) {
  for (auto model : {ArchingModel::kLogistic, ArchingModel::kProbit, ArchingModel::kRate}) {
    SCOPED_TRACE(ArchingModelName(model));
    const ArchingCurve c = KnownCurve(model);
    EXPECT_NEAR(c.ProbabilityOfArch(kB50), 0.5, 1e-14);
    EXPECT_NEAR(c.OutletAtProbability(0.5), kB50, 1e-14 * kB50);
    for (double b : LogSpaced(kB50 / 1.2, kB50 * 1.2, 9))
      EXPECT_NEAR(c.OutletAtProbability(c.ProbabilityOfArch(b)) / b, 1.0, 1e-9) << b;
    EXPECT_LT(c.OutletAtProbability(0.9), kB50);  // b90 < b50 < b10
    EXPECT_GT(c.OutletAtProbability(0.1), kB50);
    const double b = kB50 * std::exp(kScale);  // z = 1
    const double expected = model == ArchingModel::kLogistic ? 1 / (1 + std::exp(1.0))
                            : model == ArchingModel::kProbit ? 0.5 * std::erfc(1 / std::sqrt(2.0))
                                                             : 1 - std::exp(-kLn2 / std::exp(1.0));
    EXPECT_NEAR(c.ProbabilityOfArch(b), expected, 1e-14);
  }
  // Rate model, twice the exposure at b50: 1 - (1/2)^2.
  EXPECT_NEAR(KnownCurve(ArchingModel::kRate).ProbabilityOfArch(kB50, 2 * kNMax), 0.75, 1e-14);
}

std::vector<ArchingObservation> TinyCase(ArchingModel model) {
  // Two seeds at each of 8..12 mm, overlapping outcomes (arch at 11 mm, flow at 10 mm).
  const bool rate = model == ArchingModel::kRate;
  return {{8e-3, true, rate ? 5.0 : 0},    {8e-3, true, rate ? 40.0 : 0},
          {9e-3, true, rate ? 120.0 : 0},  {9e-3, true, rate ? 300.0 : 0},
          {10e-3, true, rate ? 700.0 : 0}, {10e-3, false, kNMax},
          {11e-3, true, rate ? 900.0 : 0}, {11e-3, false, kNMax},
          {12e-3, false, kNMax},           {12e-3, false, kNMax}};
}

TEST(ArchingProbability, OptimumAndProfileEndsMatchABruteForceReference) {
  for (auto model : {ArchingModel::kLogistic, ArchingModel::kProbit, ArchingModel::kRate})
    for (bool bias_reduction : {true, false}) {
      SCOPED_TRACE(ArchingModelName(model) + (bias_reduction ? " bias-reduced" : " plain"));
      const bool firth = bias_reduction && model != ArchingModel::kRate;
      const auto obs = TinyCase(model);
      ArchingFitOptions o = OptionsFor(model);
      o.bias_reduction = bias_reduction;
      const ArchingCurve c = FitArchingCurve(obs, o);
      ASSERT_TRUE(c.fitted);
      ASSERT_FALSE(c.separated);
      auto reference = [&](double mu, double scale) {
        return ReferenceLogLikelihood(model, obs, mu, scale, o.exposure, firth);
      };
      // The reported l is the (penalised) likelihood of the reported curve (same formula,
      // other code).
      EXPECT_NEAR(c.log_likelihood, reference(c.location, c.scale), 1e-9);
      double grid_best = -std::numeric_limits<double>::infinity();
      for (int i = 0; i <= 600; ++i)
        for (int j = 0; j <= 600; ++j) {
          const double mu = std::log(6e-3) + std::log(16.0 / 6.0) * i / 600;
          const double ls = std::log(0.005) + std::log(2.0 / 0.005) * j / 600;
          grid_best = std::max(grid_best, reference(mu, std::exp(ls)));
        }
      // Ceres must not lose to the grid (1e-6: its convergence tolerance); the grid (steps
      // 1.6e-3 in mu, 1e-2 in ln s) must come within 1e-2 of it, or the optimum is not real.
      EXPECT_GE(c.log_likelihood, grid_best - 1e-6);
      EXPECT_LE(c.log_likelihood, grid_best + 1e-2);
      ASSERT_FALSE(c.interval_open_low);
      ASSERT_FALSE(c.interval_open_high);
      for (double end : {c.b50_low, c.b50_high}) {
        const double lp =
            ReferenceProfile(model, obs, std::log(end), o.min_scale, o.exposure, 200000, firth);
        // 1e-3: the reference grid's shortfall and the root's bisection are both far below it.
        EXPECT_NEAR(2 * (c.log_likelihood - lp), kChi2At90, 1e-3) << end;
      }
    }
}

}  // namespace
}  // namespace silo::calibration
