// Periodic boundaries of the DEM box, per axis (LAMMPS `boundary p`): a particle leaving through
// `hi` re-enters at `lo`. Only pair geometry is periodic: every particle-particle separation is the
// minimum image, d -= L round(d / L) along each periodic axis, and the cell list wraps. Walls are
// not imaged, so a wall must be translation-invariant along a periodic axis (a plane or plane
// strip parallel to it). Positions are wrapped into [lo, hi) only when the neighbour lists are
// rebuilt; between rebuilds a particle may sit up to skin/2 outside, which the minimum image
// covers, and the skin check compares unwrapped displacements since the build, as before.
//
// The minimum image is unique if every interacting pair is closer than L/2: hence the rule that
// L exceed 2 x (largest diameter + skin) (checked at Simulation::Initialize, with at least three
// cells of the list, so a cell's neighbours along the axis are three distinct cells).
#pragma once

#include <cmath>
#include <string>

#include "silo/dem/vec3.hpp"

namespace silo::dem {

struct PeriodicAxis {
  bool enabled = false;
  double lo = 0.0;                           ///< lower bound of the periodic box [m]
  double hi = 1.0;                           ///< upper bound [m] (> lo)
  double Length() const { return hi - lo; }  ///< L [m]
};

struct PeriodicOptions {
  PeriodicAxis x, y, z;
  bool Any() const { return x.enabled || y.enabled || z.enabled; }
  const PeriodicAxis& Axis(int d) const { return d == 0 ? x : d == 1 ? y : z; }
  bool IsValid(std::string* error) const;
};

/// The periodic box in the form the loops use: length 0 on a non-periodic axis.
struct PeriodicBox {
  double lo[3] = {0, 0, 0};
  double length[3] = {0, 0, 0};  ///< [m]; 0 = not periodic
  double half[3] = {0, 0, 0};    ///< L/2 [m]

  explicit PeriodicBox(const PeriodicOptions& o = {}) {
    for (int d = 0; d < 3; ++d)
      if (o.Axis(d).enabled) {
        lo[d] = o.Axis(d).lo;
        length[d] = o.Axis(d).Length();
        half[d] = 0.5 * length[d];
      }
  }
  bool Periodic(int d) const { return length[d] > 0.0; }
  bool Any() const { return Periodic(0) || Periodic(1) || Periodic(2); }

  /// Minimum image of one component along axis d. Raw differences are within (-3L/2, 3L/2)
  /// (positions within skin/2 of the box between rebuilds), so one shift suffices.
  double Image(double delta, int d) const {
    if (length[d] == 0.0) return delta;
    if (delta > half[d]) return delta - length[d];
    if (delta < -half[d]) return delta + length[d];
    return delta;
  }
  Vec3 Image(Vec3 delta) const { return {Image(delta.x, 0), Image(delta.y, 1), Image(delta.z, 2)}; }

  /// Coordinate v wrapped into [lo, lo + L) along a periodic axis d (unchanged otherwise).
  double Wrap(double v, int d) const {
    if (length[d] == 0.0) return v;
    double w = v - length[d] * std::floor((v - lo[d]) / length[d]);
    if (w >= lo[d] + length[d]) w = lo[d];  // rounding of a value just below lo
    return w;
  }
};

}  // namespace silo::dem
