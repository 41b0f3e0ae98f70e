// Velocity-Verlet integration of translation and rotation, Eqs. (2)-(3) of the paper, as LIGGGHTS'
// `fix nve/sphere`: half kick, drift, forces, half kick. Spheres: J = 2/5 m R^2, so the angular
// update needs no orientation. Velocity-dependent forces (damping, drag) see the half-step
// velocity, as in LIGGGHTS. Each function is a plain loop over [begin, end) of the SoA arrays.
#pragma once

#include <cstddef>
#include <limits>

#include "silo/dem/particles.hpp"

namespace silo::dem {

/// The half kick of particle i with h = dt/2: v += h (F/m + g), w += h T/J (inlined into the
/// loops below, which stay one pass over the arrays).
inline void KickOne(Particles& p, std::size_t i, double h, const Vec3& g) {
  const double a = h * p.inv_mass[i];
  p.vx[i] += a * p.fx[i] + h * g.x;
  p.vy[i] += a * p.fy[i] + h * g.y;
  p.vz[i] += a * p.fz[i] + h * g.z;
  const double b = h * p.inv_inertia[i];
  p.wx[i] += b * p.tx[i];
  p.wy[i] += b * p.ty[i];
  p.wz[i] += b * p.tz[i];
}

/// v += dt/2 (F/m + g), w += dt/2 T/J, x += dt v for particles [begin, end). Returns the largest
/// squared displacement since (xb, yb, zb), the positions at the last neighbour-list build [m^2],
/// or NaN when a position is NaN (a plain running maximum would drop it: NaN > m is false), so
/// that the step's rebuild check stops the run rather than carry the NaN on.
inline double KickDrift(Particles& p, std::size_t begin, std::size_t end, double dt, const Vec3& g,
                        const double* xb, const double* yb, const double* zb) {
  const double h = 0.5 * dt;
  double max_d2 = 0.0;
  bool nan = false;
  for (std::size_t i = begin; i < end; ++i) {
    KickOne(p, i, h, g);
    p.x[i] += dt * p.vx[i];
    p.y[i] += dt * p.vy[i];
    p.z[i] += dt * p.vz[i];
    const double dx = p.x[i] - xb[i], dy = p.y[i] - yb[i], dz = p.z[i] - zb[i];
    const double d2 = dx * dx + dy * dy + dz * dz;
    max_d2 = d2 > max_d2 ? d2 : max_d2;
    nan = nan || d2 != d2;
  }
  return nan ? std::numeric_limits<double>::quiet_NaN() : max_d2;
}

/// v += dt/2 (F/m + g), w += dt/2 T/J for particles [begin, end).
inline void Kick(Particles& p, std::size_t begin, std::size_t end, double dt, const Vec3& g) {
  const double h = 0.5 * dt;
  for (std::size_t i = begin; i < end; ++i) KickOne(p, i, h, g);
}

}  // namespace silo::dem
