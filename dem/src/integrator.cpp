// Velocity-Verlet kick and drift (integrator.hpp). Both loops are compiled for each instruction
// set (isa_clones.hpp) over restrict pointers: as inline loops over the Particles vectors they
// ran scalar, since the compiler could not rule out that the arrays overlap, and took ~11 % of
// the bench packing's time (20,000 particles, one thread; docs/dem.md, twelfth pass). Each lane
// does the IEEE operations of the scalar loop in the same order, so results are bitwise the same;
// the largest displacement is a maximum, exact in any order, with NaN tracked on its own.
#include "silo/dem/integrator.hpp"

#include <limits>

#include "isa_clones.hpp"

namespace silo::dem {

namespace {
// The half kick of particles [begin, end), then, with kDrift, the drift and the largest squared
// displacement since (xb, yb, zb) (NaN if a position is NaN). One loop body for both public
// functions, inlined into each of their instruction-set clones (`flatten`).
template <bool kDrift>
inline double KickLoop(Particles& p, std::size_t begin, std::size_t end, double dt, const Vec3& g,
                       const double* xb_in, const double* yb_in, const double* zb_in) {
  const double h = 0.5 * dt;
  const double hgx = h * g.x, hgy = h * g.y, hgz = h * g.z;
  double* __restrict x = p.x.data();
  double* __restrict y = p.y.data();
  double* __restrict z = p.z.data();
  double* __restrict vx = p.vx.data();
  double* __restrict vy = p.vy.data();
  double* __restrict vz = p.vz.data();
  double* __restrict wx = p.wx.data();
  double* __restrict wy = p.wy.data();
  double* __restrict wz = p.wz.data();
  const double* __restrict fx = p.fx.data();
  const double* __restrict fy = p.fy.data();
  const double* __restrict fz = p.fz.data();
  const double* __restrict tx = p.tx.data();
  const double* __restrict ty = p.ty.data();
  const double* __restrict tz = p.tz.data();
  const double* __restrict inv_mass = p.inv_mass.data();
  const double* __restrict inv_inertia = p.inv_inertia.data();
  const double* __restrict xb = xb_in;
  const double* __restrict yb = yb_in;
  const double* __restrict zb = zb_in;
  double max_d2 = 0.0;
  int nan = 0;
#pragma omp simd reduction(max : max_d2) reduction(| : nan)
  for (std::size_t i = begin; i < end; ++i) {
    const double a = h * inv_mass[i];
    const double vxi = vx[i] + (a * fx[i] + hgx);
    const double vyi = vy[i] + (a * fy[i] + hgy);
    const double vzi = vz[i] + (a * fz[i] + hgz);
    vx[i] = vxi;
    vy[i] = vyi;
    vz[i] = vzi;
    const double b = h * inv_inertia[i];
    wx[i] += b * tx[i];
    wy[i] += b * ty[i];
    wz[i] += b * tz[i];
    if constexpr (kDrift) {
      const double xi = x[i] + dt * vxi, yi = y[i] + dt * vyi, zi = z[i] + dt * vzi;
      x[i] = xi;
      y[i] = yi;
      z[i] = zi;
      const double dx = xi - xb[i], dy = yi - yb[i], dz = zi - zb[i];
      const double d2 = dx * dx + dy * dy + dz * dz;
      max_d2 = d2 > max_d2 ? d2 : max_d2;
      nan |= static_cast<int>(d2 != d2);
    }
  }
  return nan ? std::numeric_limits<double>::quiet_NaN() : max_d2;
}
}  // namespace

SILO_DEM_CLONES
double KickDrift(Particles& p, std::size_t begin, std::size_t end, double dt, const Vec3& g,
                 const double* xb, const double* yb, const double* zb) {
  return KickLoop<true>(p, begin, end, dt, g, xb, yb, zb);
}

SILO_DEM_CLONES
void Kick(Particles& p, std::size_t begin, std::size_t end, double dt, const Vec3& g) {
  KickLoop<false>(p, begin, end, dt, g, nullptr, nullptr, nullptr);
}

}  // namespace silo::dem
