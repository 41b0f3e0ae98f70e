#include "silo/calibration/cohesion_fit.hpp"

#include <ceres/ceres.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_min.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "silo/core/validation.hpp"

namespace silo::calibration {

const std::array<CohesionQuantity, 5>& CohesionQuantities() {
  using R = CohesionRunResult;
  using T = CohesionTarget;
  static const std::array<CohesionQuantity, 5> quantities = {{
      // An arched run has no TOMAS fit (no t76, v_st); it has b_min = b and (zero) mass flows.
      {"t76", &R::t76, &R::t76_stderr, &T::t76, &T::t76_sigma, false},
      {"b_min", &R::b_min, &R::b_min_stderr, &T::b_min, &T::b_min_sigma, true},
      {"v_st", &R::v_st, &R::v_st_stderr, &T::v_st, &T::v_st_sigma, false},
      {"mass_flow", &R::mass_flow, &R::mass_flow_stderr, &T::mass_flow, &T::mass_flow_sigma, true},
      {"mass_flow_bulk", &R::mass_flow_bulk, &R::mass_flow_bulk_stderr, &T::mass_flow_bulk,
       &T::mass_flow_bulk_sigma, true},
  }};
  return quantities;
}

bool CohesionTarget::IsValid(std::string* error) const {
  bool any = false;
  for (const CohesionQuantity& q : CohesionQuantities()) {
    if (!(this->*q.target)) continue;
    any = true;
    const std::string sigma_name = std::string(q.name) + "_sigma";
    if (!Check(error, std::isfinite(*(this->*q.target)), q.name, *(this->*q.target),
               "must be finite") ||
        !Check(error, this->*q.sigma > 0, sigma_name.c_str(), this->*q.sigma,
               "must be > 0 (same unit as the quantity)"))
      return false;
  }
  return Check(error, any, "target", 0,
               "give at least one of t76, b_min, v_st, mass_flow, mass_flow_bulk");
}

CohesionTarget CohesionTarget::WidenedBy(const std::vector<CohesionRunResult>& runs) const {
  CohesionTarget t = *this;
  if (curves < 1) return t;
  for (const CohesionQuantity& q : CohesionQuantities()) {
    if (!(t.*q.target)) continue;
    std::vector<double> sd;  // per-run scatter sqrt(n) x stderr of each replicated evaluation
    for (const auto& r : runs)
      if (r.replicates >= 2)
        sd.push_back(r.*q.stderr_of_mean * std::sqrt(static_cast<double>(r.replicates)));
    if (sd.empty()) continue;
    std::nth_element(sd.begin(), sd.begin() + sd.size() / 2, sd.end());
    t.*q.sigma = std::max(t.*q.sigma, sd[sd.size() / 2] / std::sqrt(static_cast<double>(curves)));
  }
  return t;
}

double CohesionTarget::Mismatch(const CohesionRunResult& r) const {
  double sum = 0;
  for (const CohesionQuantity& q : CohesionQuantities()) {
    if (!(this->*q.target)) continue;
    const double sigma2 = std::pow(this->*q.sigma, 2) + std::pow(r.*q.stderr_of_mean, 2);
    sum += std::pow(r.*q.value - *(this->*q.target), 2) / sigma2;
  }
  return sum;
}

CohesionRunResult AverageReplicates(const std::vector<CohesionRunResult>& runs) {
  if (runs.empty()) throw CalibrationError("AverageReplicates: no runs");
  CohesionRunResult mean;
  mean.k = runs.front().k;
  mean.replicates = static_cast<int>(runs.size());
  for (const auto& r : runs) {
    if (r.k != mean.k) throw CalibrationError("AverageReplicates: replicates at different k");
    mean.arched_replicates += r.arched ? 1 : 0;
  }
  mean.arched = mean.arched_replicates == mean.replicates;
  for (const CohesionQuantity& q : CohesionQuantities()) {
    std::vector<double> v;
    for (const auto& r : runs)
      if (q.defined_when_arched || !r.arched || mean.arched) v.push_back(r.*q.value);
    double m = 0;
    for (double x : v) m += x / static_cast<double>(v.size());
    double var = 0;
    for (double x : v) var += (x - m) * (x - m);
    mean.*q.value = m;
    mean.*q.stderr_of_mean =
        v.size() > 1
            ? std::sqrt(var / static_cast<double>(v.size() - 1) / static_cast<double>(v.size()))
            : 0.0;
  }
  return mean;
}

bool CohesionFitOptions::IsValid(std::string* error) const {
  return Check(error, k_min > 0, "k_min", k_min, "must be > 0 [J/m^3]") &&
         Check(error, k_max > k_min, "k_max", k_max, "must be > k_min [J/m^3]") &&
         Check(error, surrogate_points >= 2, "surrogate_points", surrogate_points,
               "must be >= 2") &&
         Check(error, max_runs >= surrogate_points + 1, "max_runs", max_runs,
               "must leave at least one check run after the surrogate points") &&
         Check(error, k_tolerance > 0 && k_tolerance < 1, "k_tolerance", k_tolerance,
               "must be in (0, 1)") &&
         Check(error, check_mismatch > 0, "check_mismatch", check_mismatch, "must be > 0");
}

const CohesionRunResult& CachedCohesionRunner::Run(double k) {
  const auto it = cache_.find(k);
  if (it != cache_.end()) return it->second;
  if (remaining() <= 0)
    throw CalibrationError("the budget of " + std::to_string(budget_) + " DEM runs is spent");
  CohesionRunResult r = runner_(k);
  r.k = k;
  for (const CohesionQuantity& q : CohesionQuantities())
    if (!std::isfinite(r.*q.value) || !std::isfinite(r.*q.stderr_of_mean))
      throw CalibrationError("the DEM run at k = " + std::to_string(k) +
                             " J/m^3 returned a non-finite " + q.name);
  order_.push_back(k);
  raw_.emplace(k, r);
  cache_.emplace(k, r);
  if (pool_) PoolScatter();
  return cache_.at(k);
}

// Three replicates give a standard error with two degrees of freedom, which is itself uncertain
// by a factor of two or more (one benchmark evaluation reported 1.5e-5 where its neighbours had
// 5-10e-5); the per-run scatter pooled over every evaluation so far has 2 x evaluations degrees
// of freedom. It assumes the scatter does not change much with k (near arching it grows).
void CachedCohesionRunner::PoolScatter() {
  for (const CohesionQuantity& q : CohesionQuantities()) {
    double sum = 0, dof = 0;
    for (const auto& [k, r] : raw_) {
      if (r.replicates < 2) continue;
      const double n = r.replicates;
      sum += std::pow(r.*q.stderr_of_mean, 2) * n * (n - 1);  // (n - 1) s^2
      dof += n - 1;
    }
    if (dof == 0) continue;
    const double pooled_sd = std::sqrt(sum / dof);
    for (auto& [k, r] : cache_)
      if (r.replicates >= 2)
        r.*q.stderr_of_mean = pooled_sd / std::sqrt(static_cast<double>(r.replicates));
  }
}

std::vector<CohesionRunResult> CachedCohesionRunner::History() const {
  std::vector<CohesionRunResult> out;
  for (double k : order_) out.push_back(cache_.at(k));
  return out;
}

namespace {

// Weighted least-squares quadratic in x = log k (degree min(2, n-1)) per matched quantity, with
// the covariance of its coefficients for the surrogate's prediction variance. Each run is
// weighted by 1/stderr^2 (replicate scatter) times a Gaussian kernel in x around `centre` with
// width `bandwidth`: infinite for the first, global fit; after check runs a local fit whose bias
// shrinks as runs gather near the estimate while noise is still averaged over several runs.
// The covariance is the sandwich A^-1 B A^-1 of the kernel-weighted fit, scaled by the residual
// variance when no run has a replicate error.
struct Surrogate {
  struct Model {
    const CohesionQuantity* quantity;
    double x0 = 0;                                // centre: u = x - x0 keeps X well conditioned
    Eigen::Vector3d c = Eigen::Vector3d::Zero();  // c0 + c1 u + c2 u^2
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  };
  std::vector<Model> models;

  void Fit(const std::vector<CohesionRunResult>& runs, const CohesionTarget& target, double centre,
           double bandwidth) {
    models.clear();
    const int n = static_cast<int>(runs.size());
    const int p = std::min(3, n);
    Eigen::VectorXd kernel(n);
    double x0 = 0, kernel_sum = 0;
    for (int i = 0; i < n; ++i) {
      const double d = (std::log(runs[i].k) - centre) / bandwidth;
      kernel(i) = std::isfinite(bandwidth) ? std::exp(-0.5 * d * d) : 1.0;
      x0 += kernel(i) * std::log(runs[i].k);
      kernel_sum += kernel(i);
    }
    x0 /= kernel_sum;
    Eigen::MatrixXd X(n, p);
    for (int i = 0; i < n; ++i)
      for (int d = 0; d < p; ++d) X(i, d) = std::pow(std::log(runs[i].k) - x0, d);
    for (const CohesionQuantity& q : CohesionQuantities()) {
      if (!(target.*q.target)) continue;
      // Runs without a replicate error (single runs) get the median of the others, or all equal
      // errors when no run has one.
      std::vector<double> known;
      for (const auto& r : runs)
        if (r.*q.stderr_of_mean > 0) known.push_back(r.*q.stderr_of_mean);
      std::sort(known.begin(), known.end());
      const double fallback = known.empty() ? 1.0 : known[known.size() / 2];
      Eigen::VectorXd y(n), variance(n), w(n);
      for (int i = 0; i < n; ++i) {
        y(i) = runs[i].*q.value;
        const double e = runs[i].*q.stderr_of_mean > 0 ? runs[i].*q.stderr_of_mean : fallback;
        variance(i) = e * e;
        w(i) = kernel(i) / variance(i);
      }
      const Eigen::MatrixXd A = X.transpose() * w.asDiagonal() * X;
      const Eigen::MatrixXd B =
          X.transpose() * (w.array().square() * variance.array()).matrix().asDiagonal() * X;
      const auto decomposition = A.completeOrthogonalDecomposition();
      const Eigen::VectorXd c = decomposition.solve(X.transpose() * w.asDiagonal() * y);
      Model m{&q, x0};
      m.c.head(p) = c;
      const Eigen::MatrixXd A_inv = decomposition.pseudoInverse();
      Eigen::MatrixXd cov = A_inv * B * A_inv;
      if (known.empty()) {
        // No replicate errors: the weighted residual variance estimates the noise (needs n > p).
        const double dof = kernel_sum - p;
        const double rss = ((X * c - y).array().square() * w.array()).sum();
        cov *= dof > 0 ? rss / dof : 0.0;
      }
      m.covariance.topLeftCorner(p, p) = cov;
      models.push_back(m);
    }
  }
  template <class T>
  static T Value(const Model& m, const T& x) {
    const T u = x - m.x0;
    return m.c(0) + m.c(1) * u + m.c(2) * u * u;
  }
  static double PredictionVariance(const Model& m, double x) {
    const double u = x - m.x0;
    const Eigen::Vector3d phi(1.0, u, u * u);
    return std::max(0.0, phi.dot(m.covariance * phi));
  }
};

struct SurrogateResidual {
  const Surrogate* s;
  const CohesionTarget* target;
  template <class T>
  bool operator()(T const* const* parameters, T* r) const {
    const T& log_k = parameters[0][0];
    for (std::size_t i = 0; i < s->models.size(); ++i) {
      const CohesionQuantity& q = *s->models[i].quantity;
      r[i] = (Surrogate::Value(s->models[i], log_k) - *(target->*q.target)) / (target->*q.sigma);
    }
    return true;
  }
};

struct SurrogateEstimate {
  double log_k = 0;
  std::array<double, 2> one{0, 0}, two{0, 0};  // intervals in ln k
  bool open = false;                           // an interval reaches the search range's end
};

// D(x) of the inverse-prediction interval (see CohesionFitResult).
double PredictionDistance(const Surrogate& s, const CohesionTarget& target, double x) {
  double d = 0;
  for (const auto& m : s.models) {
    const double sigma2 =
        std::pow(target.*(m.quantity->sigma), 2) + Surrogate::PredictionVariance(m, x);
    d += std::pow(Surrogate::Value(m, x) - *(target.*(m.quantity->target)), 2) / sigma2;
  }
  return d;
}

// The connected set around x_hat where D(x) <= D(x_hat) + z^2, on a fine grid (D is cheap).
std::array<double, 2> InversePredictionInterval(const Surrogate& s, const CohesionTarget& target,
                                                double x_hat, double lo, double hi, double z,
                                                bool* open) {
  const double limit = PredictionDistance(s, target, x_hat) + z * z;
  const double h = (hi - lo) / 4000.0;
  std::array<double, 2> interval{x_hat, x_hat};
  for (int dir = 0; dir < 2; ++dir) {
    const double step = dir == 0 ? -h : h;
    double x = x_hat;
    while (true) {
      const double next = std::clamp(x + step, lo, hi);
      if (next == x) {
        *open = true;
        break;
      }
      if (PredictionDistance(s, target, next) > limit) break;
      x = next;
    }
    interval[dir] = x;
  }
  return interval;
}

SurrogateEstimate FitThroughSurrogate(const Surrogate& s, const CohesionTarget& target,
                                      const CohesionFitOptions& o, double start_log_k) {
  SurrogateEstimate e;
  e.log_k = start_log_k;
  ceres::Problem problem;
  auto* cost =
      new ceres::DynamicAutoDiffCostFunction<SurrogateResidual>(new SurrogateResidual{&s, &target});
  cost->AddParameterBlock(1);
  cost->SetNumResiduals(static_cast<int>(s.models.size()));
  problem.AddResidualBlock(cost, nullptr, &e.log_k);
  problem.SetParameterLowerBound(&e.log_k, 0, std::log(o.k_min));
  problem.SetParameterUpperBound(&e.log_k, 0, std::log(o.k_max));
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  if (!summary.IsSolutionUsable())
    throw CalibrationError("the surrogate fit of k failed: " + summary.message);
  const double lo = std::log(o.k_min), hi = std::log(o.k_max);
  e.one = InversePredictionInterval(s, target, e.log_k, lo, hi, 1.0, &e.open);
  e.two = InversePredictionInterval(s, target, e.log_k, lo, hi, 2.0, &e.open);
  return e;
}

CohesionFitResult Finish(std::string strategy, CachedCohesionRunner& cached, double k,
                         const CohesionTarget& target, std::string note) {
  CohesionFitResult r;
  r.strategy = std::move(strategy);
  r.k = k;
  r.final_run = cached.Run(k);
  r.mismatch = target.WidenedBy(cached.History()).Mismatch(r.final_run);
  r.runs = cached.History();
  r.dem_runs = cached.runs();
  r.note = std::move(note);
  return r;
}

// Direct search: the range of evaluated ln k whose mismatch is within z^2 of the best one, i.e.
// the trial k that agree with the target as well as the best one within z sigma. Each mismatch
// carries its own run's noise, so a curvature estimate at the best point (the textbook chi^2
// interval) is noise-driven and far too narrow; this range is the honest summary of what the
// search saw. Sets *open if it reaches the first or last evaluated point.
std::array<double, 2> EvaluatedRange(const std::map<double, double>& seen, double best_value,
                                     double z, bool* open) {
  std::array<double, 2> range{std::numeric_limits<double>::infinity(),
                              -std::numeric_limits<double>::infinity()};
  for (const auto& [x, m] : seen)
    if (m <= best_value + z * z) {
      range[0] = std::min(range[0], x);
      range[1] = std::max(range[1], x);
    }
  if (range[0] == seen.begin()->first || range[1] == seen.rbegin()->first) *open = true;
  return range;
}

// The initial k of both strategies: surrogate_points log-spaced over [k_min, k_max], as ln k.
std::vector<double> ScanPoints(const CohesionFitOptions& o) {
  const double a = std::log(o.k_min), b = std::log(o.k_max);
  std::vector<double> xs;
  for (int i = 0; i < o.surrogate_points; ++i)
    xs.push_back(a + (b - a) * i / (o.surrogate_points - 1));
  return xs;
}

void SetInterval(CohesionFitResult& r, const SurrogateEstimate& e) {
  r.k_interval_1sigma = {std::exp(e.one[0]), std::exp(e.one[1])};
  r.k_interval_2sigma = {std::exp(e.two[0]), std::exp(e.two[1])};
  r.log_k_stderr = 0.5 * (e.one[1] - e.one[0]);
  r.interval_reaches_range_end = e.open;
}

}  // namespace

CohesionFitResult FitCohesionSurrogate(const CohesionRunner& runner, const CohesionTarget& target,
                                       const CohesionFitOptions& o) {
  RequireValid(target);
  RequireValid(o);
  CachedCohesionRunner cached(runner, o.max_runs, o.pool_replicate_scatter);
  const double a = std::log(o.k_min), b = std::log(o.k_max);
  for (double x : ScanPoints(o)) cached.Run(std::exp(x));
  Surrogate s;
  double log_k = 0.5 * (a + b);
  bool first = true;
  while (true) {
    // First pass: a smooth global model through all initial runs. Refinements: a kernel-weighted
    // local quadratic around the last estimate (Surrogate::Fit), so the surrogate's bias shrinks
    // as check runs gather there.
    const std::vector<CohesionRunResult> runs = cached.History();
    double bandwidth = std::numeric_limits<double>::infinity();
    if (!first) {
      // Local refit: the kernel spans at least the four runs nearest the estimate and at least a
      // quarter of the range, so a quadratic is never pinned to three close, noisy runs.
      std::vector<double> distance;
      for (const auto& r : runs) distance.push_back(std::abs(std::log(r.k) - log_k));
      std::sort(distance.begin(), distance.end());
      bandwidth = std::max(0.25 * (b - a), distance[std::min<std::size_t>(3, distance.size() - 1)]);
    }
    const CohesionTarget widened = target.WidenedBy(runs);
    s.Fit(runs, widened, log_k, bandwidth);
    first = false;
    const SurrogateEstimate estimate = FitThroughSurrogate(s, widened, o, log_k);
    log_k = estimate.log_k;
    const CohesionRunResult& check = cached.Run(std::exp(log_k));
    const double mismatch = target.WidenedBy(cached.History()).Mismatch(check);
    if (mismatch <= o.check_mismatch) {
      CohesionFitResult r =
          Finish("surrogate", cached, std::exp(log_k), target, "check run within the target");
      SetInterval(r, estimate);
      return r;
    }
    if (cached.remaining() <= 0) {
      CohesionFitResult r = Finish("surrogate", cached, std::exp(log_k), target,
                                   "budget spent before the check run met the target");
      SetInterval(r, estimate);
      r.within_budget = false;
      return r;
    }
  }
}

CohesionFitResult FitCohesionDirect(const CohesionRunner& runner, const CohesionTarget& target,
                                    const CohesionFitOptions& o) {
  RequireValid(target);
  RequireValid(o);
  CachedCohesionRunner cached(runner, o.max_runs, o.pool_replicate_scatter);
  // Exceptions must not cross GSL's C frames: a spent budget is flagged and the point rejected.
  bool budget_hit = false;
  std::map<double, double> seen;
  auto f = [&](double log_k) {
    if (cached.remaining() <= 0 && !seen.count(log_k)) {
      budget_hit = true;
      return std::numeric_limits<double>::max();
    }
    const CohesionRunResult& run = cached.Run(std::exp(log_k));
    const double m = target.WidenedBy(cached.History()).Mismatch(run);
    seen[log_k] = m;
    return m;
  };
  // Coarse scan (the surrogate's points, so both strategies start from the same information).
  const std::vector<double> xs = ScanPoints(o);
  const int n = static_cast<int>(xs.size());
  std::vector<double> fs;
  for (double x : xs) fs.push_back(f(x));
  const int best = static_cast<int>(std::min_element(fs.begin(), fs.end()) - fs.begin());
  if (best == 0 || best == n - 1) {
    return Finish("direct", cached, std::exp(xs[best]), target,
                  "the best k is at the end of the search range: widen [k_min, k_max]");
  }
  gsl_set_error_handler_off();
  struct Context {
    decltype(f)* fn;
  } ctx{&f};
  gsl_function F;
  F.function = [](double x, void* p) { return (*static_cast<Context*>(p)->fn)(x); };
  F.params = &ctx;
  std::unique_ptr<gsl_min_fminimizer, decltype(&gsl_min_fminimizer_free)> minimizer(
      gsl_min_fminimizer_alloc(gsl_min_fminimizer_brent), gsl_min_fminimizer_free);
  if (gsl_min_fminimizer_set_with_values(minimizer.get(), &F, xs[best], fs[best], xs[best - 1],
                                         fs[best - 1], xs[best + 1], fs[best + 1]) != GSL_SUCCESS)
    throw CalibrationError(
        "gsl_min_fminimizer_set_with_values: the scan did not bracket a minimum");
  std::string note = "converged to the k tolerance";
  bool within_budget = true;
  for (int it = 0; it < 100; ++it) {
    const int status = gsl_min_fminimizer_iterate(minimizer.get());
    if (budget_hit) {
      note = "budget spent before the k tolerance was reached";
      within_budget = false;
      break;
    }
    if (status != GSL_SUCCESS)
      throw CalibrationError(std::string("gsl_min_fminimizer_iterate failed: ") +
                             gsl_strerror(status));
    const double lo = gsl_min_fminimizer_x_lower(minimizer.get());
    const double hi = gsl_min_fminimizer_x_upper(minimizer.get());
    if (std::exp(hi - lo) - 1.0 < o.k_tolerance) break;  // bracket narrower than the tolerance
  }
  // The best k evaluated so far (Brent's x_minimum is always an evaluated point).
  const auto best_seen = std::min_element(
      seen.begin(), seen.end(), [](const auto& l, const auto& r) { return l.second < r.second; });
  const double k = std::exp(best_seen->first);
  CohesionFitResult r = Finish("direct", cached, k, target, note);
  r.within_budget = within_budget;
  // The interval from every evaluation's mismatch with the final pooled scatter.
  std::map<double, double> final_mismatch;
  const CohesionTarget widened = target.WidenedBy(cached.History());
  for (const auto& run : cached.History()) final_mismatch[std::log(run.k)] = widened.Mismatch(run);
  seen = final_mismatch;
  bool open = false;
  const auto one = EvaluatedRange(seen, widened.Mismatch(r.final_run), 1.0, &open);
  const auto two = EvaluatedRange(seen, widened.Mismatch(r.final_run), 2.0, &open);
  r.k_interval_1sigma = {std::exp(one[0]), std::exp(one[1])};
  r.k_interval_2sigma = {std::exp(two[0]), std::exp(two[1])};
  r.log_k_stderr = 0.5 * (one[1] - one[0]);
  r.interval_reaches_range_end = open;
  return r;
}

}  // namespace silo::calibration
