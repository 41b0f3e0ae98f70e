#include "silo/dem/analysis/plane_coarse_graining.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "silo/core/csv.hpp"
#include "silo/core/error.hpp"
#include "silo/core/validation.hpp"

namespace silo::dem::analysis {

bool PlaneGrid::IsValid(std::string* error) const {
  return Check(error, x_max > x_min, "x_max", x_max, "must be > x_min [m]") &&
         Check(error, x_bins >= 1, "x_bins", x_bins, "must be >= 1") &&
         Check(error, z_max > z_min, "z_max", z_max, "must be > z_min [m]") &&
         Check(error, z_bins >= 1, "z_bins", z_bins, "must be >= 1") &&
         Check(error, depth > 0, "depth", depth, "must be > 0 [m]") &&
         Check(error, width > 0, "width", width, "must be > 0 [m]") &&
         Check(error, cutoff >= 2, "cutoff", cutoff, "must be >= 2 widths");
}

PlaneFields CoarseGrainPlane(const ParticleView& p, const PlaneGrid& g) {
  RequireValid(g);
  p.Validate();
  PlaneFields f;
  f.grid = g;
  const std::size_t nodes = static_cast<std::size_t>(g.x_bins) * g.z_bins;
  f.solid_fraction.assign(nodes, 0.0);
  f.density.assign(nodes, 0.0);
  std::vector<double> px(nodes, 0.0), py(nodes, 0.0), pz(nodes, 0.0);
  const double w2 = g.width * g.width;
  const double cut = g.cutoff * g.width;
  const double e = std::erf(g.cutoff / std::sqrt(2.0));
  const double norm = 1.0 / (2.0 * std::numbers::pi * w2 * e * e * g.depth);
  const double dx = (g.x_max - g.x_min) / g.x_bins;
  const double dz = (g.z_max - g.z_min) / g.z_bins;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double volume = 4.0 / 3.0 * std::numbers::pi * p.radius[i] * p.radius[i] * p.radius[i];
    const int k0 = std::max(0, static_cast<int>(std::floor((p.x[i] - cut - g.x_min) / dx)));
    const int k1 = std::min(g.x_bins - 1, static_cast<int>(std::ceil((p.x[i] + cut - g.x_min) / dx)));
    const int j0 = std::max(0, static_cast<int>(std::floor((p.z[i] - cut - g.z_min) / dz)));
    const int j1 = std::min(g.z_bins - 1, static_cast<int>(std::ceil((p.z[i] + cut - g.z_min) / dz)));
    for (int k = k0; k <= k1; ++k) {
      const double xx = g.X(k) - p.x[i];
      if (std::abs(xx) > cut) continue;
      const double across = norm * std::exp(-xx * xx / (2 * w2));
      for (int j = j0; j <= j1; ++j) {
        const double zz = g.Z(j) - p.z[i];
        if (std::abs(zz) > cut) continue;
        const double phi = across * std::exp(-zz * zz / (2 * w2));
        const std::size_t n = f.Index(k, j);
        f.solid_fraction[n] += volume * phi;
        f.density[n] += p.mass[i] * phi;
        px[n] += p.mass[i] * p.vx[i] * phi;
        py[n] += p.mass[i] * p.vy[i] * phi;
        pz[n] += p.mass[i] * p.vz[i] * phi;
      }
    }
  }
  f.v_x.assign(nodes, 0.0);
  f.v_y.assign(nodes, 0.0);
  f.v_z.assign(nodes, 0.0);
  for (std::size_t n = 0; n < nodes; ++n) {
    if (f.density[n] > 0) {
      f.v_x[n] = px[n] / f.density[n];
      f.v_y[n] = py[n] / f.density[n];
      f.v_z[n] = pz[n] / f.density[n];
    }
  }
  return f;
}

void PlaneFields::WriteCsv(const std::string& path) const {
  CsvWriter csv({"x", "z", "solid_fraction", "porosity", "density", "v_x", "v_z", "v_y", "speed"});
  for (int k = 0; k < grid.x_bins; ++k)
    for (int j = 0; j < grid.z_bins; ++j) {
      const std::size_t n = Index(k, j);
      csv.AddRow({grid.X(k), grid.Z(j), solid_fraction[n], 1.0 - solid_fraction[n], density[n], v_x[n], v_z[n],
                  v_y[n], std::sqrt(v_x[n] * v_x[n] + v_y[n] * v_y[n] + v_z[n] * v_z[n])});
    }
  csv.Write(path);
}

}  // namespace silo::dem::analysis
