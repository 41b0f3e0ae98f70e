// The probability that an outlet arches, fitted to replicate runs by maximum likelihood
// (issue 33; ../shared/reference/models.md section 9).
//
// Near its threshold, whether a hopper outlet b' arches is a random event that depends on the fill
// (To, Lai & Pak, PRL 86 (2001) 71; Zuriguel et al., PRE 71 (2005) 051303; Janda et al., EPL 84
// (2008) 44002). So an outlet reduction with several fill seeds per outlet does not give a sharp
// b_min but observations (b'_i, outcome_i), and the result is a curve P(arch | b') with b50 (the
// outlet at which half the fills arch) and its confidence interval. Three models, all with two
// parameters, a location mu = ln b50 and a scale s > 0 in ln b' (x = ln b'):
//
//   logistic  P(arch | x) = 1 / (1 + exp((x - mu)/s))
//   probit    P(arch | x) = Phi((mu - x)/s)
//   rate      each grain that passes closes the outlet with probability p = 1 - exp(-lambda),
//             lambda(x) = (ln 2 / N*) exp((mu - x)/s) (a power law in b', p ~ b'^(-1/s)): a run
//             that arched after N_i grains contributes exp(-lambda N_i) (1 - exp(-lambda)), one
//             stopped without an arch after N_i grains (flowed, or still undecided: censored)
//             exp(-lambda N_i). P(arch before N grains) = 1 - exp(-lambda N), so mu = ln b50 is
//             the outlet at which a run of N* = `exposure` grains arches with probability 1/2.
//             This model does not depend on the observation window: a longer window gives
//             larger N_i, not a different lambda (models.md section 9).
//
// P(arch) falls with b' in every model. b_q is the outlet at which a fraction q of fills arch
// (for the rate model: within N* grains), so b90 < b50 < b10.
//
// Bias reduction (bias_reduction, on by default for logistic and probit): the likelihood is
// multiplied by Jeffreys' prior sqrt(det I(a, b)) in the canonical parameters eta = a + b ln b'
// (Firth, Biometrika 80 (1993) 27), so that separated and quasi-separated data (few seeds, all
// agreeing) give a finite fit, and the profile of the penalised likelihood is the interval
// (Heinze & Schemper, Stat. Med. 21 (2002) 2409). Without it the plain likelihood is used as
// below; with it, separated data keep the fit's b50 and the gap joins the interval.
//
// Interval of b50: profile likelihood, {mu : 2 (l_max - max_s l(mu, s)) <= chi2_1(confidence)}
// (2.706 for 90 %), with s = min_scale + e^t so that s stays above min_scale. When the data are
// separated (every arched outlet lies below every outlet that flowed, so the likelihood grows
// without bound as s -> 0), the maximum-likelihood curve is a step somewhere in the gap between
// the largest arched and the smallest flowed outlet; then `separated` is true, b50 is the
// geometric midpoint of the gap, and the interval is the union of the gap and the profile
// interval with s >= min_scale (with 3 or more agreeing seeds at an edge outlet the profile alone
// ends inside the gap). For the rate model data count as separated only if every arched run
// arched before any grain left (grains = 0): an arch after some grains keeps the likelihood
// finite. Mixed outcomes at a single outlet leave s unidentified: s = min_scale, an interval open
// at both ends, and the note says so. Coverage of the 90 % interval measured in
// tests/calibration/arching_probability_test.cpp (100 replications, 7 outlets x 6 seeds): 91
// (logistic), 81 (probit: its steep curve often leaves mixed outcomes at one outlet only, where
// 0, 1, 5 or 6 arches of 6 are rejected; 83.6 % over 2,000 replications) and 87 (rate).
#pragma once

#include <string>
#include <vector>

namespace silo::calibration {

enum class ArchingModel { kLogistic, kProbit, kRate };

/// "logistic" | "probit" | "rate"; throws CalibrationError for any other name.
ArchingModel ArchingModelNamed(const std::string& name);
std::string ArchingModelName(ArchingModel model);

struct ArchingObservation {
  double outlet = 0;    ///< b' [m], > 0
  bool arched = false;  ///< the run ended in an arch (rate model: false = censored)
  double grains = 0;    ///< rate model: grains that left before the arch or the end of the run [-]
};

struct ArchingFitOptions {
  ArchingModel model = ArchingModel::kLogistic;
  double confidence = 0.90;  ///< of the b50 interval, in (0, 1)
  double exposure = 0;       ///< rate model: N* [grains] at which b50 is stated, > 0
  double min_scale = 1e-3;   ///< lower bound of s [-] (ln b' units), > 0
  /// Logistic and probit: maximise the likelihood with Firth's penalty 0.5 ln det I (the
  /// Jeffreys prior; see the header comment). The rate model has none.
  bool bias_reduction = true;
};

struct ArchingCurve {
  ArchingModel model = ArchingModel::kLogistic;
  /// false when the observations hold no arch or no flow (then b50 is only bounded: see
  /// `bound_note`, and b50/interval are 0).
  bool fitted = false;
  bool separated = false;  ///< see the header comment
  double location = 0;     ///< mu = ln(b50 / 1 m)
  double scale = 0;        ///< s [-]
  double exposure = 0;     ///< rate model: N* [grains]
  double confidence = 0.90;
  double b50 = 0, b50_low = 0, b50_high = 0;  ///< [m]
  double b10 = 0, b90 = 0;                    ///< [m] (see the header comment)
  double gap_low = 0, gap_high = 0;  ///< separated: largest arched, smallest flowed outlet [m]
  bool interval_open_low = false, interval_open_high = false;  ///< interval reached the data's end
  double log_likelihood = 0;
  int observations = 0, arches = 0;
  std::string note;  ///< how the interval was found (profile likelihood, or the gap)

  /// P(arch | b') [-]; for the rate model within `grains` (<= 0: the exposure N*).
  double ProbabilityOfArch(double outlet, double grains = 0) const;
  /// b_q [m]: the outlet at which a fraction q in (0, 1) of fills arch.
  double OutletAtProbability(double q) const;
};

/// Fits the model. Throws CalibrationError for an invalid option or observation (non-positive or
/// non-finite outlet, negative grains, rate model without exposure), naming the value.
ArchingCurve FitArchingCurve(const std::vector<ArchingObservation>& observations,
                             const ArchingFitOptions& options);

}  // namespace silo::calibration
