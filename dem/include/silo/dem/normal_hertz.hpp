// Normal contact: Hertz spring with Tsuji-type viscous damping, Eq. (4) of the paper; Hertz 1882,
// Tsuji, Tanaka & Ishida, Powder Technol. 71 (1992) 239. Implemented as LIGGGHTS 3.8
// `normal_model_hertz.h` (models.md section 4):
//   S_n = 2 Y* sqrt(R* delta),  k_n = 4/3 Y* sqrt(R* delta),
//   gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*),   F_n = k_n delta - gamma_n v_n,
// with v_n = (v_i - v_j).n (negative while approaching), so damping opposes the relative motion.
// The damping root is taken apart: sqrt(S_n m*) = sqrt(2 Y*) q with q = sqrt(m* sqrt(R* delta)),
// and the tangential gamma_t = -2 sqrt(5/6) beta sqrt(8 G*) q uses the same q, so a contact takes
// one square root for both coefficients instead of two. The constant factors are per material
// pair (PairParameters::damping_normal, damping_tangential, TsujiDampingConstant below). Same
// value in exact arithmetic; in doubles it differs from LIGGGHTS' sqrt(S_n m*) by rounding
// (measured in docs/dem.md, eighth pass). On Zen 3 the kernel is bound by its square roots.
// Optional no-tension clamp (LIGGGHTS `limitForce`): F_n >= 0 before cohesion is added.
#pragma once

#include <cmath>

namespace silo::dem {

inline constexpr double kSqrtFiveSixths = 0.91287092917527685576;

/// -2 sqrt(5/6) beta sqrt(modulus) [Pa^(1/2)]: the damping coefficient per unit of the contact's
/// q = sqrt(m* sqrt(R* delta)) [kg^(1/2) m^(1/2)]. beta [-] (<= 0); modulus [Pa]: 2 Y* for the
/// normal coefficient (S_n = 2 Y* sqrt(R* delta)), 8 G* for the tangential one (k_t = 8 G* ...).
inline double TsujiDampingConstant(double beta, double modulus) {
  return -2.0 * kSqrtFiveSixths * beta * std::sqrt(modulus);
}

/// q = sqrt(m* sqrt(R* delta)) [kg^(1/2) m^(1/2)], shared by the normal and tangential damping.
inline double DampingRoot(double mass_eff, double sqrt_rd) { return std::sqrt(mass_eff * sqrt_rd); }

struct NormalHertzTsuji {
  struct Result {
    double force;         ///< F_n [N], positive = repulsive (elastic + damping)
    double elastic;       ///< k_n delta [N]
    double sqrt_rd;       ///< sqrt(R* delta) [m], reused by the tangential model
    double damping_root;  ///< q = sqrt(m* sqrt(R* delta)) [kg^(1/2) m^(1/2)], reused too
  };
  /// overlap [m] > 0, v_n [m/s], R* [m], m* [kg], Y* [Pa], damping_normal =
  /// TsujiDampingConstant(beta, 2 Y*) [Pa^(1/2)].
  static inline Result Evaluate(double overlap, double v_n, double radius_eff, double mass_eff,
                                double youngs_eff, double damping_normal, bool no_tension) {
    const double sqrt_rd = std::sqrt(radius_eff * overlap);
    const double k_n = (4.0 / 3.0) * youngs_eff * sqrt_rd;
    const double q = DampingRoot(mass_eff, sqrt_rd);
    const double gamma_n = damping_normal * q;
    const double elastic = k_n * overlap;
    double force = elastic - gamma_n * v_n;
    if (no_tension && force < 0.0) force = 0.0;
    return {force, elastic, sqrt_rd, q};
  }
  /// Elastic energy U(delta) = 8/15 Y* sqrt(R*) delta^(5/2) [J]; dU/d(delta) = k_n delta.
  static inline double ElasticEnergy(double overlap, double radius_eff, double youngs_eff) {
    if (overlap <= 0.0) return 0.0;
    return (8.0 / 15.0) * youngs_eff * std::sqrt(radius_eff) * std::pow(overlap, 2.5);
  }
};

}  // namespace silo::dem
