#include "silo/dem/insertion.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "silo/core/error.hpp"
#include "silo/core/validation.hpp"

namespace silo::dem {

bool InsertionRegion::IsValid(std::string* error) const {
  if (shape == Shape::kBox)
    return Check(error, hi.x > lo.x && hi.y > lo.y && hi.z > lo.z, "region.hi", "(box)",
                 "must exceed region.lo in x, y and z [m]");
  return Check(error, z_top > z_bottom, "region.z_top", z_top, "must be > z_bottom [m]") &&
         Check(error, r_bottom >= 0.0, "region.r_bottom", r_bottom, "must be >= 0 [m]") &&
         Check(error, r_top >= 0.0, "region.r_top", r_top, "must be >= 0 [m]");
}

bool InsertionOptions::IsValid(std::string* error) const {
  return Check(error, radius_min > 0.0, "radius_min", radius_min, "must be > 0 [m]") &&
         Check(error, radius_max >= radius_min, "radius_max", radius_max,
               "must be >= radius_min [m]") &&
         Check(error, density > 0.0, "density", density, "must be > 0 [kg/m^3]") &&
         Check(error, clearance >= 0.0, "clearance", clearance, "must be >= 0 [m]") &&
         Check(error, max_attempts >= 1, "max_attempts", max_attempts, "must be >= 1");
}

namespace {
// Uniform hash grid over the region's bounding box, cells of the largest diameter + clearance;
// along a periodic axis exactly over the periodic box, with wrapped coordinates.
struct Grid {
  Vec3 lo;
  double inv[3] = {1.0, 1.0, 1.0};
  int dims[3] = {1, 1, 1};
  PeriodicBox box;
  std::vector<std::int32_t> head, next;
  int Coord(double v, double l, int d) const {
    if (box.Periodic(d)) v = box.Wrap(v, d);
    // Clamped in double first: a coordinate far outside (or NaN) must not overflow the cast.
    const double c = (v - l) * inv[d];
    if (!(c >= 0.0)) return 0;
    return c >= double(dims[d] - 1) ? dims[d] - 1 : static_cast<int>(c);
  }
  std::size_t Cell(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * dims[1] + j) * dims[0] + i;
  }
  void Insert(const Particles& p, std::size_t idx) {
    const std::size_t c =
        Cell(Coord(p.x[idx], lo.x, 0), Coord(p.y[idx], lo.y, 1), Coord(p.z[idx], lo.z, 2));
    if (next.size() <= idx) next.resize(idx + 1, -1);
    next[idx] = head[c];
    head[c] = static_cast<std::int32_t>(idx);
  }
  // Neighbour cell index a = c + offset along d, wrapped on a periodic axis; -1 if outside or a
  // repeat (an axis of fewer than three cells visits each cell once).
  int Neighbour(int c, int offset, int d) const {
    const int a = c + offset;
    if (!box.Periodic(d)) return (a < 0 || a >= dims[d]) ? -1 : a;
    if (dims[d] < 3) return (a < 0 || a >= dims[d]) ? -1 : a;
    return (a + dims[d]) % dims[d];
  }
};
}  // namespace

InsertionResult InsertParticles(Particles& p, const InsertionRegion& region,
                                const InsertionOptions& o) {
  RequireValid(region);
  RequireValid(o);
  Vec3 lo = region.lo, hi = region.hi;
  if (region.shape == InsertionRegion::Shape::kFrustum) {
    const double rmax = std::max(region.r_bottom, region.r_top);
    lo = {region.axis_x - rmax, region.axis_y - rmax, region.z_bottom};
    hi = {region.axis_x + rmax, region.axis_y + rmax, region.z_top};
  }
  double r_existing = 0.0;
  for (double r : p.radius) r_existing = std::max(r_existing, r);
  const double cell = 2.0 * std::max(o.radius_max, r_existing) + o.clearance;
  Grid grid;
  grid.box = PeriodicBox(o.periodic);
  if (grid.box.Any() && region.shape != InsertionRegion::Shape::kBox)
    throw InvalidParameters("insertion: periodic axes need a box region");
  grid.lo = lo - Vec3{cell, cell, cell};
  const Vec3 ext = (hi + Vec3{cell, cell, cell}) - grid.lo;
  const double ext_arr[3] = {ext.x, ext.y, ext.z};
  double* grid_lo[3] = {&grid.lo.x, &grid.lo.y, &grid.lo.z};
  // Cells per axis counted in double first, so that a huge region is refused, not overflowed.
  constexpr double kMaxCells = 200'000'000;
  double cells_d = 1.0;
  double dims_d[3];
  for (int d = 0; d < 3; ++d) {
    dims_d[d] = grid.box.Periodic(d) ? std::max(1.0, std::floor(grid.box.length[d] / cell))
                                     : std::max(1.0, std::floor(ext_arr[d] / cell) + 1.0);
    cells_d *= dims_d[d];
  }
  if (!(cells_d <= kMaxCells))
    throw InvalidParameters(fmt::format(
        "insertion region {:.4g} x {:.4g} x {:.4g} m needs {:.3g} cells of {:.4g} m (2 x the "
        "largest radius "
        "{:.4g} m + clearance): more than {:.0e}; the region is too large for the particle size",
        hi.x - lo.x, hi.y - lo.y, hi.z - lo.z, cells_d, cell, o.radius_max, kMaxCells));
  std::size_t cells = 1;
  for (int d = 0; d < 3; ++d) {
    grid.dims[d] = static_cast<int>(dims_d[d]);
    if (grid.box.Periodic(d)) {
      *grid_lo[d] = grid.box.lo[d];
      grid.inv[d] = grid.dims[d] / grid.box.length[d];
    } else {
      grid.inv[d] = 1.0 / cell;
    }
    cells *= static_cast<std::size_t>(grid.dims[d]);
  }
  grid.head.assign(cells, -1);
  const bool pxa = grid.box.Periodic(0), pya = grid.box.Periodic(1), pza = grid.box.Periodic(2);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 x = p.Position(i);
    if ((pxa || (x.x >= grid.lo.x && x.x <= hi.x + cell)) &&
        (pya || (x.y >= grid.lo.y && x.y <= hi.y + cell)) &&
        (pza || (x.z >= grid.lo.z && x.z <= hi.z + cell)))
      grid.Insert(p, i);
  }
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  InsertionResult result;
  result.requested = o.count;
  for (std::size_t k = 0; k < o.count; ++k) {
    if (o.stop_requested != nullptr && o.stop_requested->load(std::memory_order_relaxed)) {
      result.stopped = true;
      break;
    }
    bool placed = false;
    for (int attempt = 0; attempt < o.max_attempts && !placed; ++attempt) {
      const double r = o.radius_min + (o.radius_max - o.radius_min) * u01(rng);
      Vec3 c{lo.x + (hi.x - lo.x) * u01(rng), lo.y + (hi.y - lo.y) * u01(rng),
             lo.z + (hi.z - lo.z) * u01(rng)};
      // Inside the region with the whole sphere.
      if (region.shape == InsertionRegion::Shape::kBox) {
        if ((!pxa && (c.x - r < lo.x || c.x + r > hi.x)) ||
            (!pya && (c.y - r < lo.y || c.y + r > hi.y)) ||
            (!pza && (c.z - r < lo.z || c.z + r > hi.z)))
          continue;
      } else {
        if (c.z - r < region.z_bottom || c.z + r > region.z_top) continue;
        const double s = (c.z - region.z_bottom) / (region.z_top - region.z_bottom);
        const double rw = region.r_bottom + s * (region.r_top - region.r_bottom);
        // Distance from the centre to the slanted wall, measured normal to it.
        const double slope = (region.r_top - region.r_bottom) / (region.z_top - region.z_bottom);
        const double rho = std::hypot(c.x - region.axis_x, c.y - region.axis_y);
        if ((rw - rho) / std::sqrt(1.0 + slope * slope) < r) continue;
      }
      const int ci = grid.Coord(c.x, grid.lo.x, 0), cj = grid.Coord(c.y, grid.lo.y, 1),
                ck = grid.Coord(c.z, grid.lo.z, 2);
      bool free = true;
      for (int dk = -1; dk <= 1 && free; ++dk)
        for (int dj = -1; dj <= 1 && free; ++dj)
          for (int di = -1; di <= 1 && free; ++di) {
            const int a = grid.Neighbour(ci, di, 0), b = grid.Neighbour(cj, dj, 1),
                      cc = grid.Neighbour(ck, dk, 2);
            if (a < 0 || b < 0 || cc < 0) continue;
            for (std::int32_t j = grid.head[grid.Cell(a, b, cc)]; j >= 0; j = grid.next[j]) {
              const double gap = Norm(grid.box.Image(c - p.Position(j))) - r - p.radius[j];
              if (gap < o.clearance) {
                free = false;
                break;
              }
            }
          }
      if (!free) continue;
      const std::size_t idx = p.Add(c, r, o.density, o.material, o.velocity);
      grid.Insert(p, idx);
      result.mass += p.mass[idx];
      ++result.inserted;
      placed = true;
    }
    if (!placed) break;
  }
  return result;
}

}  // namespace silo::dem
