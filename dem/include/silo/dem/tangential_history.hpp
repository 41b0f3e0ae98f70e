// Tangential contact: Mindlin & Deresiewicz (1953) no-slip spring with history, viscous damping and
// the Coulomb limit, Eq. (5) of the paper. Implemented as LIGGGHTS 3.8 `tangential_model_history.h`
// (models.md section 4):
//   shear += v_t,rel dt; shear -= (shear.n) n          (history follows the rolling contact)
//   k_t = 8 G* sqrt(R* delta); gamma_t = -2 sqrt(5/6) beta sqrt(k_t m*)
//   F_t = -k_t shear; if |F_t| > mu |F_N|: F_t *= mu|F_N|/|F_t|, shear = -F_t/k_t (no damping)
//   else F_t -= gamma_t v_t,rel.
// Two rewrites that are exact in real arithmetic and save the kernel a square root and a division
// (both share one unit on x86 CPUs): gamma_t = damping_tangential q with the q the normal model
// computed (normal_hertz.hpp), and the sliding history -F_t/k_t = shear mu|F_N|/|F_t| is the
// projected shear times the same ratio that scales the force.
// F_N is the normal force the Coulomb limit sees; see CoulombBasis in contact_model.hpp (by
// default the Hertz + damping force, without cohesion, as LIGGGHTS 3.8 does).
// History (3 doubles) is zeroed by the caller when the contact opens.
#pragma once

#include <cmath>

#include "silo/dem/normal_hertz.hpp"
#include "silo/dem/vec3.hpp"

namespace silo::dem {

struct TangentialMindlinHistory {
  static constexpr int kHistorySize = 3;
  /// Returns F_t on body i [N]. v_t_rel: tangential relative velocity of the contact points
  /// [m/s]; sqrt_rd = sqrt(R* delta) [m]; damping_root = q = sqrt(m* sqrt(R* delta))
  /// [kg^(1/2) m^(1/2)] (NormalHertzTsuji::Result); G* [Pa]; damping_tangential =
  /// TsujiDampingConstant(beta, 8 G*) [Pa^(1/2)]; mu [-]; coulomb_force = |F_N| [N]; dt [s];
  /// shear: history [m], updated.
  static inline Vec3 Evaluate(const Vec3& v_t_rel, const Vec3& normal, double sqrt_rd,
                              double damping_root, double shear_eff, double damping_tangential,
                              double friction, double coulomb_force, double dt, double* shear) {
    Vec3 s{shear[0] + v_t_rel.x * dt, shear[1] + v_t_rel.y * dt, shear[2] + v_t_rel.z * dt};
    s -= Dot(s, normal) * normal;
    const double k_t = 8.0 * shear_eff * sqrt_rd;
    Vec3 f = -k_t * s;
    const double f_shear2 = k_t * k_t * Dot(s, s);
    const double f_limit = friction * coulomb_force;
    if (f_shear2 > f_limit * f_limit) {  // then f_shear2 > 0 (a NaN fails the comparison)
      const double scale = f_limit / std::sqrt(f_shear2);
      f *= scale;
      s *= scale;
    } else {
      const double gamma_t = damping_tangential * damping_root;
      f -= gamma_t * v_t_rel;
    }
    shear[0] = s.x;
    shear[1] = s.y;
    shear[2] = s.z;
    return f;
  }
};

}  // namespace silo::dem
