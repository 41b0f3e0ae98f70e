#include "silo/analysis/coarse_graining.hpp"

#include <gsl/gsl_sf_bessel.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "silo/core/csv.hpp"
#include "silo/core/error.hpp"
#include "silo/core/validation.hpp"

namespace silo::analysis {

namespace {

// A particle in the grid's frame: its transverse coordinate s and its velocity along s (u), along
// the other transverse direction (t) and along z.
struct TransverseFrame {
  double s, u, t;
};

// The kernel's transverse weight at one node: of the scalar fields (solid fraction, density, the
// z momentum) and of the transverse momenta (u, t); `inside` false where the kernel is cut.
struct TransverseWeight {
  double scalar, vector;
  bool inside;
};

// The sums over particles at every node: V phi, m phi and the three momenta.
struct Moments {
  std::vector<double> solid, density, p_u, p_z, p_t;
};

// The r-z grid: s = r, u = v_r, t = v_theta; the azimuthal average of a 3D Gaussian.
struct AxisymmetricAxis {
  const AxisymmetricGrid& g;
  int bins() const { return g.r_bins; }
  double Norm() const { return std::pow(2.0 * std::numbers::pi * g.width * g.width, -1.5); }
  TransverseFrame Frame(const ParticleView& p, std::size_t i) const {
    const double ri = std::hypot(p.x[i], p.y[i]);
    if (!(ri > 0)) return {ri, 0.0, 0.0};
    return {ri, (p.x[i] * p.vx[i] + p.y[i] * p.vy[i]) / ri,
            (p.x[i] * p.vy[i] - p.y[i] * p.vx[i]) / ri};
  }
  double Reach() const { return 7.5 * g.width; }  // exp(-7.5^2/2) ~ 6e-13
  double Node(int k) const { return g.R(k); }
  double Spacing() const { return g.r_max / g.r_bins; }
  double Origin() const { return 0.0; }
  TransverseWeight Weight(double r, double ri) const {
    const double w2 = g.width * g.width;
    const double a = r * ri / w2;
    const double radial = std::exp(-(r - ri) * (r - ri) / (2 * w2));
    return {radial * gsl_sf_bessel_I0_scaled(a), radial * gsl_sf_bessel_I1_scaled(a), true};
  }
};

// The x-z grid: s = x, u = v_x, t = v_y (along the periodic depth); a Gaussian in x.
struct PlaneAxis {
  const PlaneGrid& g;
  int bins() const { return g.x_bins; }
  double Norm() const {
    const double e = std::erf(g.cutoff / std::sqrt(2.0));
    return 1.0 /
           (2.0 * std::numbers::pi * g.width * g.width * e * g.depth);  // z's erf is the kernel's
  }
  TransverseFrame Frame(const ParticleView& p, std::size_t i) const {
    return {p.x[i], p.vx[i], p.vy[i]};
  }
  double Reach() const { return g.cutoff * g.width; }
  double Node(int k) const { return g.X(k); }
  double Spacing() const { return (g.x_max - g.x_min) / g.x_bins; }
  double Origin() const { return g.x_min; }
  TransverseWeight Weight(double x, double xi) const {
    const double xx = x - xi;
    if (std::abs(xx) > Reach()) return {0.0, 0.0, false};
    const double across = std::exp(-xx * xx / (2 * g.width * g.width));
    return {across, across, true};
  }
};

// The one kernel: the z part and the accumulation are common, the transverse part is the axis'.
template <class Axis>
Moments Accumulate(const ParticleView& p, const Axis& axis, double z_min, double z_max, int z_bins,
                   double width, double cutoff) {
  const std::size_t nodes = static_cast<std::size_t>(axis.bins()) * z_bins;
  Moments m{std::vector<double>(nodes, 0.0), std::vector<double>(nodes, 0.0),
            std::vector<double>(nodes, 0.0), std::vector<double>(nodes, 0.0),
            std::vector<double>(nodes, 0.0)};
  const double w2 = width * width;
  const double norm = axis.Norm() / std::erf(cutoff / std::sqrt(2.0));
  const double cut = cutoff * width;
  const double dz = (z_max - z_min) / z_bins;
  const double ds = axis.Spacing();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const TransverseFrame f = axis.Frame(p, i);
    const double volume = 4.0 / 3.0 * std::numbers::pi * p.radius[i] * p.radius[i] * p.radius[i];
    const int j0 = std::max(0, static_cast<int>(std::floor((p.z[i] - cut - z_min) / dz)));
    const int j1 = std::min(z_bins - 1, static_cast<int>(std::ceil((p.z[i] + cut - z_min) / dz)));
    const int k0 =
        std::max(0, static_cast<int>(std::floor((f.s - axis.Reach() - axis.Origin()) / ds)));
    const int k1 = std::min(axis.bins() - 1,
                            static_cast<int>(std::ceil((f.s + axis.Reach() - axis.Origin()) / ds)));
    for (int k = k0; k <= k1; ++k) {
      const TransverseWeight w = axis.Weight(axis.Node(k), f.s);
      if (!w.inside) continue;
      for (int j = j0; j <= j1; ++j) {
        const double zz = z_min + (j + 0.5) * (z_max - z_min) / z_bins - p.z[i];  // the grid's Z(j)
        if (std::abs(zz) > cut) continue;
        const double axial = norm * std::exp(-zz * zz / (2 * w2));
        const std::size_t n = static_cast<std::size_t>(k) * z_bins + j;
        const double phi = axial * w.scalar;
        m.solid[n] += volume * phi;
        m.density[n] += p.mass[i] * phi;
        m.p_z[n] += p.mass[i] * p.vz[i] * phi;
        m.p_u[n] += p.mass[i] * f.u * axial * w.vector;
        m.p_t[n] += p.mass[i] * f.t * axial * w.vector;
      }
    }
  }
  return m;
}

// Mass-weighted velocity: momentum / density, 0 where there is no mass.
std::vector<double> Velocity(const std::vector<double>& momentum,
                             const std::vector<double>& density) {
  std::vector<double> v(momentum.size(), 0.0);
  for (std::size_t n = 0; n < v.size(); ++n)
    if (density[n] > 0) v[n] = momentum[n] / density[n];
  return v;
}

}  // namespace

bool AxisymmetricGrid::IsValid(std::string* error) const {
  return Check(error, r_max > 0, "r_max", r_max, "must be > 0 [m]") &&
         Check(error, r_bins >= 1, "r_bins", r_bins, "must be >= 1") &&
         Check(error, z_max > z_min, "z_max", z_max, "must be > z_min [m]") &&
         Check(error, z_bins >= 1, "z_bins", z_bins, "must be >= 1") &&
         Check(error, width > 0, "width", width, "must be > 0 [m]") &&
         Check(error, cutoff >= 2, "cutoff", cutoff, "must be >= 2 widths");
}

bool PlaneGrid::IsValid(std::string* error) const {
  return Check(error, x_max > x_min, "x_max", x_max, "must be > x_min [m]") &&
         Check(error, x_bins >= 1, "x_bins", x_bins, "must be >= 1") &&
         Check(error, z_max > z_min, "z_max", z_max, "must be > z_min [m]") &&
         Check(error, z_bins >= 1, "z_bins", z_bins, "must be >= 1") &&
         Check(error, depth > 0, "depth", depth, "must be > 0 [m]") &&
         Check(error, width > 0, "width", width, "must be > 0 [m]") &&
         Check(error, cutoff >= 2, "cutoff", cutoff, "must be >= 2 widths");
}

AxisymmetricFields CoarseGrain(const ParticleView& p, const AxisymmetricGrid& g) {
  RequireValid(g);
  p.Validate();
  Moments m = Accumulate(p, AxisymmetricAxis{g}, g.z_min, g.z_max, g.z_bins, g.width, g.cutoff);
  AxisymmetricFields f;
  f.grid = g;
  f.v_r = Velocity(m.p_u, m.density);
  f.v_z = Velocity(m.p_z, m.density);
  f.v_theta = Velocity(m.p_t, m.density);
  f.solid_fraction = std::move(m.solid);
  f.density = std::move(m.density);
  return f;
}

PlaneFields CoarseGrainPlane(const ParticleView& p, const PlaneGrid& g) {
  RequireValid(g);
  p.Validate();
  Moments m = Accumulate(p, PlaneAxis{g}, g.z_min, g.z_max, g.z_bins, g.width, g.cutoff);
  PlaneFields f;
  f.grid = g;
  f.v_x = Velocity(m.p_u, m.density);
  f.v_y = Velocity(m.p_t, m.density);
  f.v_z = Velocity(m.p_z, m.density);
  f.solid_fraction = std::move(m.solid);
  f.density = std::move(m.density);
  return f;
}

void AxisymmetricFields::WriteCsv(const std::string& path) const {
  CsvWriter csv(
      {"r", "z", "solid_fraction", "porosity", "density", "v_r", "v_z", "v_theta", "speed"});
  for (int k = 0; k < grid.r_bins; ++k)
    for (int j = 0; j < grid.z_bins; ++j) {
      const std::size_t n = Index(k, j);
      csv.AddRow({grid.R(k), grid.Z(j), solid_fraction[n], 1.0 - solid_fraction[n], density[n],
                  v_r[n], v_z[n], v_theta[n],
                  std::sqrt(v_r[n] * v_r[n] + v_z[n] * v_z[n] + v_theta[n] * v_theta[n])});
    }
  csv.Write(path);
}

void PlaneFields::WriteCsv(const std::string& path) const {
  CsvWriter csv({"x", "z", "solid_fraction", "porosity", "density", "v_x", "v_z", "v_y", "speed"});
  for (int k = 0; k < grid.x_bins; ++k)
    for (int j = 0; j < grid.z_bins; ++j) {
      const std::size_t n = Index(k, j);
      csv.AddRow({grid.X(k), grid.Z(j), solid_fraction[n], 1.0 - solid_fraction[n], density[n],
                  v_x[n], v_z[n], v_y[n],
                  std::sqrt(v_x[n] * v_x[n] + v_y[n] * v_y[n] + v_z[n] * v_z[n])});
    }
  csv.Write(path);
}

}  // namespace silo::analysis
