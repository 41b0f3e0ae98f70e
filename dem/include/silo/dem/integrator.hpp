// Velocity-Verlet integration of translation and rotation, Eqs. (2)-(3) of the paper, as LIGGGHTS'
// `fix nve/sphere`: half kick, drift, forces, half kick. Spheres: J = 2/5 m R^2, so the angular
// update needs no orientation. Velocity-dependent forces (damping, drag) see the half-step
// velocity, as in LIGGGHTS. Each function is a plain loop over [begin, end) of the SoA arrays.
#pragma once

#include <cstddef>

#include "silo/dem/particles.hpp"

namespace silo::dem {

/// v += dt/2 (F/m + g), w += dt/2 T/J, x += dt v for particles [begin, end). Returns the largest
/// squared displacement since (xb, yb, zb), the positions at the last neighbour-list build [m^2],
/// or NaN when a position is NaN (a plain running maximum would drop it: NaN > m is false), so
/// that the step's rebuild check stops the run rather than carry the NaN on.
double KickDrift(Particles& p, std::size_t begin, std::size_t end, double dt, const Vec3& g,
                 const double* xb, const double* yb, const double* zb);

/// v += dt/2 (F/m + g), w += dt/2 T/J for particles [begin, end).
void Kick(Particles& p, std::size_t begin, std::size_t end, double dt, const Vec3& g);

}  // namespace silo::dem
