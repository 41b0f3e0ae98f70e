// Maximum likelihood of P(arch | b') over (mu, s) and the profile-likelihood interval of b50
// (issue 33; arching_probability.hpp has the models, models.md section 9 the rate model).
//
// The optimiser works on (mu, t) with s = min_scale + exp(t): the bound s > min_scale holds
// without a constrained solver, and s -> min_scale (separated or quasi-separated data) is
// t -> -inf, where the gradient vanishes and the line search simply stops. Every likelihood term
// is written so that it stays finite where the probability is tiny (softplus, log Phi by erfc or
// its asymptotic series, log(1 - exp(-lambda)) as log(-expm1(-lambda))).
//
// Each model's log-likelihood is concave in (a, b) = (-mu/s, 1/s) (log-concave links: logistic,
// probit, complementary log-log), so at fixed mu it is unimodal in ln s and its profile in mu is
// quasi-concave. That is why a golden-section search in ln s gives the profile, and why the roots
// of the profile deficit can be bracketed by stepping outward from mu_hat.
//
// Separated data (arched outlets all below flowed ones; for the rate model also every arch at
// grains = 0, since an arch after N > 0 grains bounds lambda and the likelihood stays finite):
// the maximum is taken over the gap at s >= min_scale, b50 is the gap's geometric midpoint, and
// the interval is the union of the gap and the profile interval. Mixed outcomes at a single
// outlet leave s unidentified: s = min_scale, and the flat profile opens both ends.
#include "silo/calibration/arching_probability.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>
#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "silo/calibration/tomas_fit.hpp"  // CalibrationError

namespace silo::calibration {

ArchingModel ArchingModelNamed(const std::string& name) {
  if (name == "logistic") return ArchingModel::kLogistic;
  if (name == "probit") return ArchingModel::kProbit;
  if (name == "rate") return ArchingModel::kRate;
  throw CalibrationError(fmt::format("arching model '{}': must be logistic, probit or rate", name));
}

std::string ArchingModelName(ArchingModel model) {
  switch (model) {
    case ArchingModel::kLogistic:
      return "logistic";
    case ArchingModel::kProbit:
      return "probit";
    case ArchingModel::kRate:
      return "rate";
  }
  return "unknown";
}

namespace {

constexpr double kLn2 = 0.69314718055994530942;
constexpr double kSqrt2 = 1.41421356237309504880;
constexpr double kLnSqrt2Pi = 0.91893853320467274178;
/// Largest s the profile searches [-]: a curve this flat has no b50 worth stating.
constexpr double kMaxScale = 1e3;
/// Half-width the interval search adds to the outlets tried [ln b'] (the header's rule).
constexpr double kSearchMargin = 2.0;

double ValueOf(double v) { return v; }
template <class T, int N>
double ValueOf(const ceres::Jet<T, N>& v) {
  return v.a;
}

// --- Likelihood terms (templated for Ceres' Jets) --------------------------------------------

/// ln(1 + e^z) without overflow for large z or loss of digits for very negative z.
template <class T>
T Softplus(const T& z) {
  using std::exp;
  using std::log1p;
  if (ValueOf(z) > 0) return z + log1p(exp(-z));
  return log1p(exp(z));
}

/// ln Phi(u). erfc underflows near u = -38; below -30 the asymptotic series (relative error
/// < 105/u^8 ~ 2e-10) takes over.
template <class T>
T LogPhi(const T& u) {
  using std::erfc;
  using std::log;
  using std::log1p;
  if (ValueOf(u) > -30) return log(0.5 * erfc(-u / kSqrt2));
  const T w = 1.0 / (u * u);
  return -0.5 * u * u - log(-u) - kLnSqrt2Pi + log1p(w * (-1.0 + w * (3.0 - 15.0 * w)));
}

/// ln(1 - e^-lambda) from ln lambda: log(-expm1) keeps the digits for small lambda, and below
/// 1e-10 the series ln lambda - lambda/2 avoids exp(ln lambda) underflowing to zero.
template <class T>
T LogOneMinusExpNeg(const T& log_lambda, const T& lambda) {
  using std::expm1;
  using std::log;
  if (ValueOf(lambda) < 1e-10) return log_lambda - 0.5 * lambda;
  return log(-expm1(-lambda));
}

struct Sample {
  double x = 0;  ///< ln(b' / 1 m)
  bool arched = false;
  double grains = 0;  ///< [-]
};

struct Data {
  ArchingModel model = ArchingModel::kLogistic;
  std::vector<Sample> samples;
  double min_scale = 1e-3;
  double log_rate_offset = 0;  ///< rate model: ln(ln 2 / N*)
  double x_min = 0, x_max = 0;
  double x_mean = 0;   ///< centre of x for the penalty's sums (det I does not depend on it)
  bool firth = false;  ///< add Firth's penalty (logistic and probit, more than one outlet)
};

template <class T>
T LogLikelihoodTerm(const Data& data, const Sample& sample, const T& mu, const T& s) {
  using std::exp;
  const T z = (sample.x - mu) / s;
  switch (data.model) {
    case ArchingModel::kLogistic:
      return sample.arched ? -Softplus(z) : -Softplus(T(-z));
    case ArchingModel::kProbit:
      return sample.arched ? LogPhi(T(-z)) : LogPhi(z);
    case ArchingModel::kRate: {
      const T log_lambda = data.log_rate_offset - z;
      const T lambda = exp(log_lambda);
      // grains = 0 skips the survival factor (and inf * 0 when lambda overflows).
      const T survival = sample.grains > 0 ? T(-lambda * sample.grains) : T(0.0);
      return sample.arched ? T(survival + LogOneMinusExpNeg(log_lambda, lambda)) : survival;
    }
  }
  return T(0.0);
}

/// Firth's penalty 0.5 ln det I(a, b) in the canonical parameters of eta = a + b x (a = mu/s,
/// b = -1/s): I = sum_i w_i [1 x_i; x_i x_i^2] with the binary model's weight
/// w = f(eta)^2 / (F(eta) (1 - F(eta))) (logistic: F (1 - F)). Its maximiser is finite for
/// separated data, and the profile of the penalised likelihood gives intervals that keep their
/// coverage in small samples (Firth, Biometrika 80 (1993) 27; Heinze & Schemper, Stat. Med. 21
/// (2002) 2409).
template <class T>
T FirthPenalty(const Data& data, const T& mu, const T& s) {
  using std::exp;
  using std::log;
  T s0(0.0), s1(0.0), s2(0.0);
  for (const auto& sample : data.samples) {
    const T eta = (mu - sample.x) / s;
    const T w = data.model == ArchingModel::kLogistic
                    ? exp(-Softplus(eta) - Softplus(T(-eta)))
                    : exp(-eta * eta - 2 * kLnSqrt2Pi - LogPhi(eta) - LogPhi(T(-eta)));
    const double x = sample.x - data.x_mean;
    s0 += w;
    s1 += w * x;
    s2 += w * x * x;
  }
  return 0.5 * log(s0 * s2 - s1 * s1);
}

template <class T>
T LogLikelihood(const Data& data, const T& mu, const T& s) {
  T sum(0.0);
  for (const auto& sample : data.samples) sum += LogLikelihoodTerm(data, sample, mu, s);
  if (data.firth) sum += FirthPenalty(data, mu, s);
  return sum;
}

/// -l(mu, s = min_scale + e^t), the Ceres cost.
struct NegativeLogLikelihood {
  const Data* data;
  template <class T>
  bool operator()(const T* parameters, T* cost) const {
    using std::exp;
    const T s = data->min_scale + exp(parameters[1]);
    *cost = -LogLikelihood(*data, parameters[0], s);
    return std::isfinite(ValueOf(*cost));
  }
};

// --- One-dimensional searches ----------------------------------------------------------------

struct Maximum {
  double at = 0, value = -std::numeric_limits<double>::infinity();
};

/// Golden-section maximum of a unimodal f on [lo, hi]; the ends are evaluated too, so a maximum
/// on the boundary is returned exactly.
template <class F>
Maximum GoldenMaximum(const F& f, double lo, double hi, double tolerance) {
  constexpr double kInvPhi = 0.61803398874989484820;
  Maximum best{lo, -std::numeric_limits<double>::infinity()};
  auto consider = [&](double x, double v) {
    if (v > best.value) best = {x, v};
  };
  consider(lo, f(lo));
  consider(hi, f(hi));
  double a = lo, b = hi;
  double c = b - kInvPhi * (b - a), d = a + kInvPhi * (b - a);
  double fc = f(c), fd = f(d);
  while (b - a > tolerance) {
    if (fc >= fd) {
      b = d, d = c, fd = fc;
      c = b - kInvPhi * (b - a), fc = f(c);
    } else {
      a = c, c = d, fc = fd;
      d = a + kInvPhi * (b - a), fd = f(d);
    }
  }
  consider(c, fc);
  consider(d, fd);
  return best;
}

struct ProfilePoint {
  double log_likelihood = 0;
  double scale = 0;
};

/// max over s in [min_scale, kMaxScale] of l(mu, s), by golden section in ln s.
ProfilePoint Profile(const Data& data, double mu) {
  const auto l = [&](double log_s) { return LogLikelihood(data, mu, std::exp(log_s)); };
  const Maximum m = GoldenMaximum(l, std::log(data.min_scale),
                                  std::log(std::max(kMaxScale, 10 * data.min_scale)), 1e-9);
  return {m.value, std::exp(m.at)};
}

/// max over mu in [lo, hi] of the profile (quasi-concave, so golden section applies).
Maximum MaximiseProfile(const Data& data, double lo, double hi) {
  return GoldenMaximum([&](double mu) { return Profile(data, mu).log_likelihood; }, lo, hi, 1e-9);
}

struct Root {
  double mu = 0;
  bool open = false;  ///< no root before `end`: mu = end
};

/// The root of 2 (l_max - l_prof(mu)) = threshold between mu_hat and end: steps that double
/// from `step` bracket it, bisection closes the bracket to 1e-10 in ln b'.
Root ProfileRoot(const Data& data, double mu_hat, double l_max, double threshold, double end,
                 double step) {
  const auto outside = [&](double mu) {
    return 2 * (l_max - Profile(data, mu).log_likelihood) > threshold;
  };
  const double direction = end > mu_hat ? 1.0 : -1.0;
  double inside = mu_hat, h = step;
  double probe = mu_hat + direction * h;
  while (direction * (end - probe) > 0 && !outside(probe)) {
    inside = probe;
    h *= 2;
    probe = mu_hat + direction * h;
  }
  if (direction * (end - probe) <= 0) {
    if (!outside(end)) return {end, true};
    probe = end;
  }
  double out = probe;
  while (std::abs(out - inside) > 1e-10) {
    const double mid = 0.5 * (inside + out);
    (outside(mid) ? out : inside) = mid;
  }
  return {0.5 * (inside + out), false};
}

// --- The fit's steps -------------------------------------------------------------------------

void Validate(const std::vector<ArchingObservation>& observations,
              const ArchingFitOptions& options) {
  const auto fail = [](const std::string& m) { throw CalibrationError("FitArchingCurve: " + m); };
  if (observations.empty()) fail("no observations");
  if (!(options.confidence > 0 && options.confidence < 1))
    fail(fmt::format("confidence = {}: must be in (0, 1)", options.confidence));
  if (!(options.min_scale > 0 && std::isfinite(options.min_scale)))
    fail(fmt::format("min_scale = {}: must be > 0 [-]", options.min_scale));
  const bool rate = options.model == ArchingModel::kRate;
  if (rate && !(options.exposure > 0 && std::isfinite(options.exposure)))
    fail(fmt::format("exposure = {}: the rate model needs N* > 0 [grains]", options.exposure));
  for (std::size_t i = 0; i < observations.size(); ++i) {
    const auto& o = observations[i];
    if (!(o.outlet > 0 && std::isfinite(o.outlet)))
      fail(fmt::format("observation {}: outlet = {}: must be > 0 and finite [m]", i, o.outlet));
    if (!(o.grains >= 0 && std::isfinite(o.grains)))
      fail(fmt::format("observation {}: grains = {}: must be >= 0 and finite", i, o.grains));
  }
  // A censored run with no grains adds nothing (a verdict window in which nothing left is
  // possible), but when no run passed a grain while some ended without an arch, the counts were
  // not filled in.
  const auto passed = [](const ArchingObservation& o) { return o.grains > 0; };
  const auto censored = [](const ArchingObservation& o) { return !o.arched; };
  if (rate && std::none_of(observations.begin(), observations.end(), passed) &&
      std::any_of(observations.begin(), observations.end(), censored))
    fail(
        "grains = 0 in every observation: the rate model needs the grains each run passed "
        "(grains missing?)");
}

Data MakeData(const std::vector<ArchingObservation>& observations,
              const ArchingFitOptions& options) {
  Data data;
  data.model = options.model;
  data.min_scale = options.min_scale;
  if (options.model == ArchingModel::kRate)
    data.log_rate_offset = std::log(kLn2 / options.exposure);
  for (const auto& o : observations)
    data.samples.push_back({std::log(o.outlet), o.arched, o.grains});
  const auto [lo, hi] =
      std::minmax_element(data.samples.begin(), data.samples.end(),
                          [](const Sample& a, const Sample& b) { return a.x < b.x; });
  data.x_min = lo->x;
  data.x_max = hi->x;
  for (const auto& sample : data.samples) data.x_mean += sample.x / double(data.samples.size());
  // One outlet: det I = 0 for every (mu, s), the penalty has nothing to say (s is unidentified).
  data.firth =
      options.bias_reduction && options.model != ArchingModel::kRate && data.x_max > data.x_min;
  return data;
}

/// The gap between the largest arched and the smallest flowed outlet, if the outcomes are
/// separated by it. For the rate model the likelihood is unbounded only when every arch also
/// happened before any grain left (a run that arched after N > 0 grains bounds lambda), so only
/// then are its data separated.
struct Gap {
  bool separated = false;
  double low = 0, high = 0;  ///< ln b'
};

Gap FindGap(const Data& data) {
  double arched_max = -std::numeric_limits<double>::infinity();
  double flowed_min = std::numeric_limits<double>::infinity();
  bool consistent = true;
  for (const auto& s : data.samples) {
    if (s.arched) arched_max = std::max(arched_max, s.x);
    if (!s.arched) flowed_min = std::min(flowed_min, s.x);
    if (s.arched && data.model == ArchingModel::kRate && s.grains > 0) consistent = false;
  }
  return {consistent && arched_max < flowed_min, arched_max, flowed_min};
}

struct Estimate {
  double mu = 0, s = 0;
};

/// mu between the mean ln b' of arched and of flowed runs; s from the spread of the outlets
/// (a curve that rises across the outlets tried), never at the bound where Ceres' t is -inf.
Estimate StartValue(const Data& data) {
  double sum_a = 0, sum_f = 0, sum = 0, sum2 = 0;
  int n_a = 0, n_f = 0;
  for (const auto& s : data.samples) {
    (s.arched ? sum_a : sum_f) += s.x;
    ++(s.arched ? n_a : n_f);
    sum += s.x;
    sum2 += s.x * s.x;
  }
  const double n = double(data.samples.size());
  const double sd = std::sqrt(std::max(0.0, sum2 / n - (sum / n) * (sum / n)));
  return {0.5 * (sum_a / n_a + sum_f / n_f), std::max(2 * data.min_scale, 0.5 * sd)};
}

struct CeresFit {
  Estimate estimate;
  bool usable = false;
};

CeresFit MaximiseWithCeres(const Data& data, const Estimate& start) {
  double parameters[2] = {start.mu, std::log(start.s - data.min_scale)};
  ceres::GradientProblem problem(new ceres::AutoDiffFirstOrderFunction<NegativeLogLikelihood, 2>(
      new NegativeLogLikelihood{&data}));
  ceres::GradientProblemSolver::Options options;
  options.logging_type = ceres::SILENT;
  options.max_num_iterations = 1000;
  options.function_tolerance = 1e-15;
  options.gradient_tolerance = 1e-12;
  options.parameter_tolerance = 1e-14;
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(options, problem, parameters, &summary);
  const double s = data.min_scale + std::exp(parameters[1]);
  const bool usable = summary.IsSolutionUsable() && std::isfinite(parameters[0]) &&
                      std::isfinite(LogLikelihood(data, parameters[0], s));
  return {{parameters[0], s}, usable};
}

struct Interval {
  Root low, high;
};

Interval ProfileInterval(const Data& data, const Estimate& hat, double l_max, double threshold) {
  const double lo_end = std::min(data.x_min - kSearchMargin, hat.mu);
  const double hi_end = std::max(data.x_max + kSearchMargin, hat.mu);
  const double step = std::max(0.25 * hat.s, 1e-3);
  return {ProfileRoot(data, hat.mu, l_max, threshold, lo_end, step),
          ProfileRoot(data, hat.mu, l_max, threshold, hi_end, step)};
}

/// The fields every result carries, fitted or not.
ArchingCurve BaseCurve(const std::vector<ArchingObservation>& observations,
                       const ArchingFitOptions& options, int arches) {
  ArchingCurve curve;
  curve.model = options.model;
  curve.confidence = options.confidence;
  if (options.model == ArchingModel::kRate) curve.exposure = options.exposure;
  curve.observations = int(observations.size());
  curve.arches = arches;
  return curve;
}

ArchingCurve Unfitted(const std::vector<ArchingObservation>& observations,
                      const ArchingFitOptions& options, int arches) {
  ArchingCurve curve = BaseCurve(observations, options, arches);
  const auto [lo, hi] = std::minmax_element(
      observations.begin(), observations.end(),
      [](const ArchingObservation& a, const ArchingObservation& b) { return a.outlet < b.outlet; });
  curve.note =
      arches > 0
          ? fmt::format("every run arched: b50 >= the largest outlet tried ({:.6g} m)", hi->outlet)
          : fmt::format("no run arched: b50 < the smallest outlet tried ({:.6g} m)", lo->outlet);
  return curve;
}

std::string IntervalNote(const ArchingCurve& c, double threshold) {
  std::string note = fmt::format("profile likelihood: 2 (l_max - l_prof(mu)) <= {:.4f} ({:g} %)",
                                 threshold, 100 * c.confidence);
  if (c.interval_open_low)
    note += fmt::format(
        "; no lower root down to {:.6g} m (smallest ln b' - 2): b50_low is that end", c.b50_low);
  if (c.interval_open_high)
    note += fmt::format("; no upper root up to {:.6g} m (largest ln b' + 2): b50_high is that end",
                        c.b50_high);
  return note;
}

}  // namespace

double ArchingCurve::ProbabilityOfArch(double outlet, double grains) const {
  if (!(scale > 0) || (model == ArchingModel::kRate && !(exposure > 0)))
    throw CalibrationError("ArchingCurve::ProbabilityOfArch: the curve has no scale (not fitted)");
  if (!(outlet > 0 && std::isfinite(outlet)))
    throw CalibrationError(
        fmt::format("ArchingCurve::ProbabilityOfArch: outlet = {}: must be > 0 [m]", outlet));
  const double z = (std::log(outlet) - location) / scale;
  switch (model) {
    case ArchingModel::kLogistic:
      return 1 / (1 + std::exp(z));
    case ArchingModel::kProbit:
      return 0.5 * std::erfc(z / kSqrt2);
    case ArchingModel::kRate: {
      const double n = grains > 0 ? grains : exposure;
      return -std::expm1(-(kLn2 / exposure) * std::exp(-z) * n);
    }
  }
  return 0;
}

double ArchingCurve::OutletAtProbability(double q) const {
  if (!(scale > 0))
    throw CalibrationError(
        "ArchingCurve::OutletAtProbability: the curve has no scale (not fitted)");
  if (!(q > 0 && q < 1))
    throw CalibrationError(
        fmt::format("ArchingCurve::OutletAtProbability: q = {}: must be in (0, 1)", q));
  switch (model) {
    case ArchingModel::kLogistic:
      return std::exp(location + scale * std::log((1 - q) / q));
    case ArchingModel::kProbit:
      return std::exp(location - scale * gsl_cdf_ugaussian_Pinv(q));
    case ArchingModel::kRate:  // 1 - exp(-lambda N*) = q
      return std::exp(location - scale * std::log(-std::log1p(-q) / kLn2));
  }
  return 0;
}

namespace {

/// The maximum over (mu, s >= min_scale) and a note for the cases where s is not identified.
struct Optimum {
  Estimate hat;
  double l_max = 0;
  std::string note;
};

Optimum FindOptimum(const Data& data, const Gap& gap) {
  if (gap.separated &&
      !data.firth) {  // l -> 0 as s -> 0 anywhere in the gap: take the bounded maximum there
    const Maximum m = MaximiseProfile(data, gap.low, gap.high);
    return {{m.at, Profile(data, m.at).scale}, m.value, ""};
  }
  if (data.x_max == data.x_min) {  // l depends on (x - mu)/s only: a ridge, s unidentified
    const Maximum m =
        GoldenMaximum([&](double mu) { return LogLikelihood(data, mu, data.min_scale); },
                      data.x_min - kSearchMargin, data.x_max + kSearchMargin, 1e-10);
    return {{m.at, data.min_scale},
            m.value,
            "; every run used one outlet: s is not identified, the fit takes s = min_scale and "
            "the profile is flat"};
  }
  Optimum o;
  const CeresFit fit = MaximiseWithCeres(data, StartValue(data));
  o.hat = fit.estimate;
  if (!fit.usable) {  // the profile is quasi-concave: a nested golden search is a safe fallback
    const Maximum m = MaximiseProfile(data, data.x_min - kSearchMargin, data.x_max + kSearchMargin);
    o.hat = {m.at, Profile(data, m.at).scale};
    o.note = "; Ceres found no usable optimum, the profile's golden-section maximum is used";
  }
  // The profile at mu_hat is never below l(mu_hat, s_hat): polish s, so that deficits are >= 0.
  const ProfilePoint p = Profile(data, o.hat.mu);
  o.l_max = LogLikelihood(data, o.hat.mu, o.hat.s);
  if (p.log_likelihood > o.l_max) o.hat.s = p.scale, o.l_max = p.log_likelihood;
  if (o.hat.s < 1.01 * data.min_scale)
    o.note +=
        "; s reached its lower bound min_scale (the outcomes barely overlap: quasi-separated)";
  return o;
}

/// Separated data: b50 at the gap's geometric midpoint, and the gap joins the interval (as
/// s -> 0 the likelihood is flat across the gap; the profile with s >= min_scale can only widen
/// it). log_likelihood stays the bounded maximum.
void ApplyGap(ArchingCurve& c, const Gap& gap, const ArchingFitOptions& options, bool firth) {
  c.separated = true;
  if (firth) {  // the penalised fit is finite: its b50 stands, the gap joins the interval
    c.gap_low = std::exp(gap.low);
    c.gap_high = std::exp(gap.high);
    c.b50_low = std::min(c.b50_low, c.gap_low);
    c.b50_high = std::max(c.b50_high, c.gap_high);
    c.note += fmt::format(
        "; every seed agrees at every outlet (arched at b' <= {:.6g} m, flowed at b' >= {:.6g} "
        "m): the bias-reduced fit is finite and the gap is inside the interval",
        c.gap_low, c.gap_high);
    return;
  }
  c.location = 0.5 * (gap.low + gap.high);
  c.gap_low = std::exp(gap.low);
  c.gap_high = std::exp(gap.high);
  c.b50_low = std::min(c.b50_low, c.gap_low);
  c.b50_high = std::max(c.b50_high, c.gap_high);
  c.note = fmt::format(
      "every seed agrees at every outlet: arched at b' <= {:.6g} m, flowed at b' >= {:.6g} m; "
      "b50 is the gap's geometric midpoint and the interval is the gap widened by the profile "
      "likelihood with s >= min_scale = {:g} ({:g} %)",
      c.gap_low, c.gap_high, options.min_scale, 100 * options.confidence);
}

}  // namespace

ArchingCurve FitArchingCurve(const std::vector<ArchingObservation>& observations,
                             const ArchingFitOptions& options) {
  Validate(observations, options);
  const int arches = int(std::count_if(observations.begin(), observations.end(),
                                       [](const ArchingObservation& o) { return o.arched; }));
  if (arches == 0 || arches == int(observations.size()))
    return Unfitted(observations, options, arches);
  const Data data = MakeData(observations, options);
  const Gap gap = FindGap(data);
  const Optimum optimum = FindOptimum(data, gap);
  const double z = gsl_cdf_ugaussian_Pinv(0.5 * (1 + options.confidence));
  const double threshold = z * z;  // chi2_1 quantile at `confidence`
  const Interval interval = ProfileInterval(data, optimum.hat, optimum.l_max, threshold);

  ArchingCurve c = BaseCurve(observations, options, arches);
  c.fitted = true;
  c.location = optimum.hat.mu;
  c.scale = optimum.hat.s;
  c.log_likelihood = optimum.l_max;
  c.b50_low = std::exp(interval.low.mu);
  c.b50_high = std::exp(interval.high.mu);
  c.interval_open_low = interval.low.open;
  c.interval_open_high = interval.high.open;
  c.note = IntervalNote(c, threshold) + optimum.note;
  if (data.firth) c.note += "; bias-reduced (Firth) likelihood";
  if (gap.separated) ApplyGap(c, gap, options, data.firth);
  c.b50 = std::exp(c.location);
  c.b10 = c.OutletAtProbability(0.1);
  c.b90 = c.OutletAtProbability(0.9);
  return c;
}

}  // namespace silo::calibration
