#include "silo/dem/benchmark_scene.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "silo/core/atomic_file.hpp"
#include "silo/core/error.hpp"
#include "silo/core/validation.hpp"

namespace silo::dem {

bool BenchmarkOptions::IsValid(std::string* error) const {
  return Check(error, particles >= 10, "particles", particles, "must be >= 10") &&
         Check(error, threads >= 1, "threads", threads, "must be >= 1") &&
         Check(error, steps >= 1, "steps", steps, "must be >= 1") &&
         Check(error, warmup_steps >= 0, "warmup_steps", warmup_steps, "must be >= 0") &&
         Check(error, diameter > 0.0, "diameter", diameter, "must be > 0 [m]") &&
         Check(error, time_step > 0.0, "time_step", time_step, "must be > 0 [s]") &&
         Check(error, cohesion >= 0.0, "cohesion", cohesion, "must be >= 0 [J/m^3]") &&
         Check(error, skin > 0.0 && skin <= diameter, "skin", skin,
               "must be > 0 and <= the diameter [m]") &&
         Check(error, barrier_spin >= 0.0 && barrier_spin <= kMaxBarrierSpin, "barrier_spin",
               barrier_spin, fmt::format("must lie in [0, {}] [s]", kMaxBarrierSpin).c_str());
}

namespace {
constexpr double kGap = 0.9998;  // lattice spacing / diameter: 0.02 % overlap, 12 contacts

// Columns of the packing: nx = ny = ceil(cbrt(N/4 / 2)) FCC cells, as many layers as needed.
int PackingCells(std::size_t n) {
  return std::max(2, static_cast<int>(std::ceil(std::cbrt(static_cast<double>(n) / 8.0))));
}

std::vector<Vec3> FccPoints(int nx, int ny, int nz, double a, const Vec3& origin) {
  static const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  std::vector<Vec3> pts;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        for (const auto& b : basis)
          pts.push_back(origin + Vec3{(i + b[0]) * a, (j + b[1]) * a, (k + b[2]) * a});
  return pts;
}
}  // namespace

void PackingBox(const BenchmarkOptions& o, Vec3* lo, Vec3* hi) {
  const double d = o.diameter;
  const double a = std::sqrt(2.0) * d * kGap;
  const int c = PackingCells(o.particles);
  const int layers = static_cast<int>(std::ceil(static_cast<double>(o.particles) / (4.0 * c * c)));
  *lo = {0, 0, 0};
  *hi = {c * a + 0.5 * d, c * a + 0.5 * d, layers * a + 20 * d};
}

HopperGeometry BenchmarkHopperGeometry(const BenchmarkOptions& o) {
  const double d = o.diameter, angle = 20.0 * kPi / 180.0;
  HopperGeometry g;
  g.r_bottom = 5.0 * d;
  g.cone_height = 30.0 * d;
  g.r_top = g.r_bottom + g.cone_height * std::tan(angle);
  g.sink_z = -20.0 * d;
  return g;
}

void SceneBox(const Simulation& sim, const BenchmarkOptions& o, Vec3* lo, Vec3* hi) {
  if (o.scene == BenchmarkOptions::Scene::kPacking) {
    PackingBox(o, lo, hi);
    return;
  }
  const HopperGeometry g = BenchmarkHopperGeometry(o);
  double z_max = 0.0;
  for (double z : sim.particles().z) z_max = std::max(z_max, z);
  const double m = g.r_top + o.diameter;
  *lo = {-m, -m, g.sink_z};
  *hi = {m, m, std::max(z_max, g.cone_height) + 2.0 * o.diameter};
}

std::unique_ptr<Simulation> MakeBenchmarkScene(const BenchmarkOptions& o) {
  RequireValid(o);
  const double d = o.diameter, R = 0.5 * d;
  MaterialTable materials;
  Material m{"bench", 5.0e7, 0.3, 2500.0};
  PairProperties pp;
  pp.restitution = 0.85;
  pp.friction = 0.5;
  pp.cohesion_energy_density = o.cohesion;
  materials.Add(m, pp);
  SimulationOptions so;
  so.time_step = o.time_step;
  so.threads = o.threads;
  so.prefetch = o.prefetch;
  so.adapt_threads = o.adapt_threads;
  so.barrier_spin = o.barrier_spin;
  so.skin = o.skin;
  so.cohesion = CohesionChoice::kSjkr;
  so.max_expected_speed = 2.0;
  so.allow_initial_overlap = true;  // the compressed lattice
  const HopperGeometry hg = BenchmarkHopperGeometry(o);
  const double r_out = hg.r_bottom, h_cone = hg.cone_height, r_top = hg.r_top;
  const double angle = 20.0 * kPi / 180.0;
  if (o.scene == BenchmarkOptions::Scene::kHopper) {
    so.removal.enabled = true;  // the sink: below the outlet
    so.removal.lo = {-10.0 * r_top, -10.0 * r_top, hg.sink_z};
    so.removal.hi = {10.0 * r_top, 10.0 * r_top, 1e3};
  }
  auto sim = std::make_unique<Simulation>(std::move(materials), so);
  const double a = std::sqrt(2.0) * d * kGap;
  if (o.scene == BenchmarkOptions::Scene::kPacking) {
    Vec3 lo, hi;
    PackingBox(o, &lo, &hi);
    const int c = PackingCells(o.particles);
    const int layers =
        static_cast<int>(std::ceil(static_cast<double>(o.particles) / (4.0 * c * c)));
    auto pts = FccPoints(c, c, layers, a, {R * kGap, R * kGap, R * kGap});
    for (std::size_t i = 0; i < o.particles; ++i) sim->particles().Add(pts[i], R, 2500.0, 0);
    Walls& w = sim->walls();
    w.Add(PlaneWall{{0, 0, 0}, {0, 0, 1}, 0}, "floor");
    w.Add(PlaneWall{{lo.x, 0, 0}, {1, 0, 0}, 0}, "x-");
    w.Add(PlaneWall{{hi.x, 0, 0}, {-1, 0, 0}, 0}, "x+");
    w.Add(PlaneWall{{0, lo.y, 0}, {0, 1, 0}, 0}, "y-");
    w.Add(PlaneWall{{0, hi.y, 0}, {0, -1, 0}, 0}, "y+");
  } else {
    ConeFrustumWall cone;
    cone.z_bottom = 0.0;
    cone.z_top = h_cone;
    cone.r_bottom = r_out;
    cone.r_top = r_top;
    cone.bottom_edge = true;
    cone.top_edge = false;
    sim->walls().Add(cone, "cone");
    // Lattice points inside the hopper, lowest first, with a clearance of 0.05 d from the walls.
    const int c = static_cast<int>(std::ceil(2.0 * r_top / a)) + 1;
    const double height_needed = static_cast<double>(o.particles) / (0.7 * kPi * r_top * r_top) *
                                     (kPi * d * d * d / 6.0) / 0.74 * 1.5 +
                                 2.0 * h_cone;
    const int layers = static_cast<int>(std::ceil(height_needed / a)) + 2;
    sim->walls().Add(MakeCylinderWall(0, 0, r_top, h_cone, layers * a + 2 * h_cone), "cylinder");
    auto pts = FccPoints(c, c, layers, a, {-0.5 * c * a, -0.5 * c * a, R * kGap});
    std::vector<Vec3> inside;
    for (const auto& p : pts) {
      const double rho = std::hypot(p.x, p.y);
      const double rw = p.z < h_cone ? r_out + p.z * std::tan(angle) : r_top;
      if ((rw - rho) * std::cos(angle) >= R * 1.05) inside.push_back(p);
    }
    std::stable_sort(inside.begin(), inside.end(),
                     [](const Vec3& u, const Vec3& v) { return u.z < v.z; });
    if (inside.size() < o.particles) throw Error("hopper benchmark scene: lattice too small");
    for (std::size_t i = 0; i < o.particles; ++i) sim->particles().Add(inside[i], R, 2500.0, 0);
  }
  sim->Initialize();
  return sim;
}

BenchmarkResult RunBenchmark(const BenchmarkOptions& o) {
  auto sim = MakeBenchmarkScene(o);
  sim->Step(o.warmup_steps);
  double particle_steps = 0.0;
  const double t0 = omp_get_wtime();
  for (std::int64_t s = 0; s < o.steps; ++s) {
    particle_steps += static_cast<double>(sim->particles().size());
    sim->Step(1);
  }
  const double t1 = omp_get_wtime();
  BenchmarkResult r;
  r.particles = sim->particles().size();
  r.threads = o.threads;
  r.steps = o.steps;
  r.wall_seconds = t1 - t0;
  r.particle_steps_per_second = particle_steps / r.wall_seconds;
  r.bytes_per_particle = static_cast<double>(sim->MemoryBytes()) /
                         static_cast<double>(std::max<std::size_t>(1, r.particles));
  r.contacts_per_particle =
      static_cast<double>(sim->statistics().pair_contacts + sim->statistics().wall_contacts) /
      static_cast<double>(std::max<std::size_t>(1, r.particles));
  r.rebuilds = sim->statistics().rebuilds;
  r.sorts = sim->statistics().sorts;
  r.prefetching = sim->statistics().prefetching;
  r.step_threads = sim->statistics().step_threads;
  r.thread_switches = sim->statistics().thread_switches;
  r.one_thread_steps = sim->statistics().one_thread_steps;
  r.time_step = sim->time_step_report();
  const Particles& p = sim->particles();
  for (std::size_t i = 0; i < p.size(); ++i)
    r.translational_energy += 0.5 * p.mass[i] * Dot(p.Velocity(i), p.Velocity(i));
  return r;
}

void WriteLiggghtsData(const Simulation& sim, const Vec3& lo, const Vec3& hi,
                       const std::string& path) {
  const Particles& p = sim.particles();
  std::string t = "LIGGGHTS data file written by silo dem bench\n\n";
  t += fmt::format("{} atoms\n1 atom types\n\n", p.size());
  t += fmt::format("{:.17g} {:.17g} xlo xhi\n{:.17g} {:.17g} ylo yhi\n{:.17g} {:.17g} zlo zhi\n\n",
                   lo.x, hi.x, lo.y, hi.y, lo.z, hi.z);
  t += "Atoms\n\n";
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double density = p.mass[i] / (4.0 / 3.0 * kPi * std::pow(p.radius[i], 3));
    t += fmt::format("{} 1 {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", i + 1, 2.0 * p.radius[i],
                     density, p.x[i], p.y[i], p.z[i]);
  }
  WriteFileAtomically(path, t);
}

}  // namespace silo::dem
