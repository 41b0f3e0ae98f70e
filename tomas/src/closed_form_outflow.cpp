#include "silo/tomas/closed_form_outflow.hpp"

#include <string>

#include "silo/core/error.hpp"

namespace silo::tomas {

ClosedFormOutflow::ClosedFormOutflow(double A, double K, double Q) : A_(A), K_(K), Q_(Q) {
  if (!(K >= 0) || !(Q >= 0) || (K == 0 && Q == 0) || !std::isfinite(A))
    throw Error("ClosedFormOutflow: need finite A, K >= 0, Q >= 0, not both zero (A = " +
                std::to_string(A) + ", K = " + std::to_string(K) + ", Q = " + std::to_string(Q) +
                ")");
  w_ = A > 0 ? std::sqrt(K * K + Q * A) : K;
}

ClosedFormOutflow ClosedFormOutflow::FromRateEquation(const RateEquation& eq) {
  if (!eq.HasClosedForm())
    throw Error("the Kaskas drag (|v|^1.5 term) has no closed form; solve with OutflowOde");
  return ClosedFormOutflow(eq.A, eq.K, eq.Q);
}

double ClosedFormOutflow::StationaryVelocity() const { return A_ > 0 ? A_ / (K_ + w_) : 0.0; }

double ClosedFormOutflow::Velocity(double t) const {
  if (A_ <= 0 || t <= 0) return 0.0;
  return TomasVelocity(t, A_, K_, w_);
}

double ClosedFormOutflow::Acceleration(double t) const {
  const double v = Velocity(t);
  return A_ > 0 ? A_ - 2.0 * K_ * v - Q_ * v * v : 0.0;
}

double ClosedFormOutflow::Path(double t) const {
  if (A_ <= 0 || t <= 0) return 0.0;
  // h = A t/(w+K) + (1/Q) log1p(-u z), u = Q A/(2 w (w+K)) = (1 - K/w)/2, z = 1 - exp(-2 w t).
  const double z = -std::expm1(-2.0 * w_ * t);
  const double linear = A_ * t / (w_ + K_);
  const double u = Q_ * A_ / (2.0 * w_ * (w_ + K_));
  const double transient = Q_ > 0 ? std::log1p(-u * z) / Q_ : -A_ * z / (2.0 * w_ * (w_ + K_));
  return linear + transient;
}

double ClosedFormOutflow::TimeToFraction(double fraction) const {
  if (!(fraction > 0 && fraction < 1))
    throw Error("TimeToFraction: fraction = " + std::to_string(fraction) + " must be in (0, 1)");
  if (A_ <= 0)
    throw Error("TimeToFraction: no discharge (A <= 0), v never reaches a fraction of v_st");
  // v/v_st = (K + w) tanh/(K tanh + w) = f  =>  tanh(w t) = f w / (K + w - f K)
  const double y = fraction * w_ / (K_ + w_ - fraction * K_);
  return std::atanh(y) / w_;
}

}  // namespace silo::tomas
