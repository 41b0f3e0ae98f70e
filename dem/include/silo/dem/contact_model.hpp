// The contact law as a compile-time composition of small stateless sub-models (HOOMD's
// EvaluatorPair pattern, LAMMPS GRANULAR's normal/damping/tangential/rolling/cohesion split):
//   ContactModel<Cohesion, Rolling>::Evaluate(geometry, pair parameters, settings, history, dt)
// Normal is always Hertz + Tsuji damping (normal_hertz.hpp), tangential always Mindlin with
// history (tangential_history.hpp), as the paper's Eqs. (4)-(5); cohesion (cohesion_sjkr.hpp) and
// rolling (rolling_resistance.hpp) are template parameters so that a disabled feature costs
// nothing. The same Evaluate serves particle-particle and particle-wall contacts.
//
// Order as LIGGGHTS 3.8 `contact_models.h`: normal, cohesion, tangential, rolling. Whether the
// cohesion enters the Coulomb limit is a setting (CoulombBasis). The default, kRepulsiveForce
// (mu |F_n,Hertz + F_damp|, cohesion not seen), is what the LIGGGHTS 3.8 Debian package does with
// `cohesion sjkr` and no further keywords: scripts/bench_dem runs the same packing in both codes
// and the kinetic energies agree to 8 digits after 100 steps with this basis, and differ by 5 %
// with kNetNormalForce. Physically it means cohesion holds the contact together but does not add
// friction; kNetNormalForce (|F_n + F_damp - k A|, the LIGGGHTS source's `cdata.Fn += Fn_coh`
// path) is kept for comparison studies.
#pragma once

#include <cmath>
#include <cstdint>

#include "silo/dem/cohesion_sjkr.hpp"
#include "silo/dem/contact_geometry.hpp"
#include "silo/dem/material.hpp"
#include "silo/dem/normal_hertz.hpp"
#include "silo/dem/rolling_resistance.hpp"
#include "silo/dem/tangential_history.hpp"

namespace silo::dem {

/// Which normal force the Coulomb limit mu |F_N| uses.
enum class CoulombBasis : std::uint8_t {
  kRepulsiveForce,  ///< |F_n + F_damp|, cohesion not seen (LIGGGHTS 3.8 package default)
  kNetNormalForce,  ///< |F_n + F_damp - k A|, attraction reduces/increases the limit
};

struct ContactSettings {
  bool no_tension = false;  ///< clamp F_n + F_damp >= 0 before cohesion (LIGGGHTS limitForce)
  CoulombBasis coulomb_basis = CoulombBasis::kRepulsiveForce;
};

/// What a contact does to body i (body j gets -force and torque_j).
struct ContactResult {
  Vec3 force;           ///< total force on i [N]
  Vec3 torque_i;        ///< torque on i [N m]
  Vec3 torque_j;        ///< torque on j [N m]
  double normal_force;  ///< signed net normal force on i along n [N] (> 0 repulsive)
};

template <class Cohesion, class Rolling>
struct ContactModel {
  using CohesionModel = Cohesion;
  using RollingModel = Rolling;
  static constexpr int kHistorySize =
      TangentialMindlinHistory::kHistorySize + Rolling::kHistorySize;

  /// g.overlap must be > 0. history: kHistorySize doubles (zero for a new contact), updated.
  static inline ContactResult Evaluate(const ContactGeometry& g, const PairParameters& p,
                                       const ContactSettings& s, double dt, double* history) {
    const Vec3& n = g.normal;
    const double v_n = Dot(g.velocity_rel, n);
    const auto normal = NormalHertzTsuji::Evaluate(g.overlap, v_n, g.radius_eff, g.mass_eff,
                                                   p.youngs_eff, p.damping_normal, s.no_tension);
    double f_n = normal.force;
    double f_coulomb = std::abs(f_n);
    if constexpr (Cohesion::kEnabled) {
      f_n -= Cohesion::Force(g, p.cohesion);
      if (s.coulomb_basis == CoulombBasis::kNetNormalForce) f_coulomb = std::abs(f_n);
    }
    // Relative velocity of the contact points (levers R - delta/2, models.md section 4).
    const Vec3 w_lever = g.lever_i * g.omega_i + g.lever_j * g.omega_j;
    const Vec3 v_t = g.velocity_rel - v_n * n - Cross(w_lever, n);
    const Vec3 f_t = TangentialMindlinHistory::Evaluate(v_t, n, normal.sqrt_rd, normal.damping_root,
                                                        p.shear_eff, p.damping_tangential,
                                                        p.friction, f_coulomb, dt, history);
    ContactResult r;
    r.force = f_n * n + f_t;
    const Vec3 nxf = Cross(n, f_t);
    r.torque_i = -g.lever_i * nxf;
    r.torque_j = -g.lever_j * nxf;
    r.normal_force = f_n;
    if constexpr (Rolling::kEnabled) {
      const double k_n = (4.0 / 3.0) * p.youngs_eff * normal.sqrt_rd;
      const Vec3 m = Rolling::Evaluate(g.omega_i - g.omega_j, n, std::abs(f_n), k_n, g.radius_eff,
                                       p.rolling_friction, dt,
                                       history + TangentialMindlinHistory::kHistorySize);
      r.torque_i += m;
      r.torque_j -= m;
    }
    return r;
  }
};

// The compositions a run can choose (simulation.hpp dispatches on ContactModelChoice).
enum class CohesionChoice : std::uint8_t { kNone, kSjkr, kSjkr2 };
enum class RollingChoice : std::uint8_t { kNone, kConstantTorque, kElasticPlastic };

}  // namespace silo::dem
