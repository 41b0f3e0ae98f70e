#include "silo/hopper/shear_cell.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <random>

#include "silo/core/checkpoint_file.hpp"
#include "silo/core/error.hpp"
#include "silo/core/validation.hpp"
#include "silo/dem/insertion.hpp"
#include "silo/dem/simulation.hpp"
#include "silo/dem/time_step.hpp"

namespace silo::hopper {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTargetSolidFraction = 0.6;  // sets the bulk count from height_diameters
constexpr double kInsertionSolidFraction = 0.25;
constexpr std::uint16_t kBulk = 0, kBottomGrain = 1, kTopGrain = 2, kWall = 3;
constexpr double kMaxParticles = 2e6;  // as cell.count's bound
// Bound on the DEM steps of one phase: far above any real test (a whole test is ~1e6-1e7 steps),
// so only a time, strain or rate off by orders of magnitude reaches it.
constexpr double kMaxPhaseSteps = 1e10;

// The bulk count a cell of width w and height h [d] holds at the target solid fraction (monosized).
double ImpliedCount(double width_diameters, double height_diameters) {
  return kTargetSolidFraction * width_diameters * width_diameters * height_diameters / (kPi / 6.0);
}

// `steps` (a duration over the time step) as a step count, refused with the key that set it when
// it is not finite or beyond the bound: llround of a value beyond int64 is undefined (times of
// 1e300 ran phases of 0-1 steps and wrote "steps": -9223372036854771190).
std::int64_t BoundedSteps(double steps, const std::string& source, const char* key, double value,
                          const char* what) {
  if (!(steps <= kMaxPhaseSteps))  // also NaN
    throw InputError(
        {source, 0}, key, fmt::format("{:g}", value),
        fmt::format("{} takes {:.3g} DEM steps in one phase, more than the bound {:.0e}", what,
                    steps, kMaxPhaseSteps));
  return std::max<std::int64_t>(0, std::llround(steps));
}

bool IncreasingPositive(const std::vector<double>& v) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!(v[i] > 0 && std::isfinite(v[i])) || (i > 0 && !(v[i] > v[i - 1]))) return false;
  return true;
}

// Volume of the sphere (centre zc, radius r) between the planes z = a and z = b (a < b) [m^3].
double SphereSlabVolume(double zc, double r, double a, double b) {
  const double u1 = std::max(a - zc, -r), u2 = std::min(b - zc, r);
  if (u2 <= u1) return 0.0;
  const auto f = [r](double u) { return r * r * u - u * u * u / 3.0; };
  return kPi * (f(u2) - f(u1));
}

// A jammed random monolayer of discs of diameter d in the periodic square [0, L)^2: random
// sequential adsorption, then a scan of a fine grid fills every remaining hole where a disc fits,
// so no sphere of diameter >= d can pass through the layer.
std::vector<std::pair<double, double>> JammedMonolayer(double length, double d,
                                                       std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, length);
  std::vector<std::pair<double, double>> c;
  const auto image = [length](double v) { return v - length * std::round(v / length); };
  const auto fits = [&](double x, double y) {
    for (const auto& [cx, cy] : c) {
      const double dx = image(x - cx), dy = image(y - cy);
      if (dx * dx + dy * dy < d * d) return false;
    }
    return true;
  };
  int misses = 0;
  while (misses < 2000) {
    const double x = u(rng), y = u(rng);
    if (fits(x, y)) {
      c.emplace_back(x, y);
      misses = 0;
    } else {
      ++misses;
    }
  }
  const int n = std::max(1, static_cast<int>(std::ceil(length / (0.05 * d))));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double x = (i + 0.5) * length / n, y = (j + 0.5) * length / n;
      if (fits(x, y)) c.emplace_back(x, y);
    }
  return c;
}

struct LayerForces {
  dem::Vec3 top, bottom;  // [N] on the top and bottom grains
};

// The cell: the simulation, the index lists of the glued grains, the servo and the measurements.
class Cell {
 public:
  Cell(const ShearCellScene& scene, const ShearRunOptions& options, bool flat_bottom_wall,
       const dem::Particles* bulk_and_top)
      : scene_(scene), options_(options) {
    const double d = scene.MeanDiameter();
    d_ = d;
    length_ = scene.cell.width_diameters * d;
    area_ = length_ * length_;
    two_sided_ = !flat_bottom_wall;

    dem::MaterialTable materials;
    dem::Material base = scene.particle_material, top = scene.particle_material;
    base.name += " (glued base)";
    top.name += " (glued lid)";
    materials.Add(scene.particle_material, scene.particle_particle);
    materials.Add(base, scene.particle_particle);
    materials.Add(top, scene.particle_particle);
    materials.Add(scene.wall_material, scene.particle_particle);
    materials.SetPair(kBulk, kWall, scene.particle_wall);
    materials.Finalize();

    // Time step as the hopper builder takes it: from the bounds of the smallest particle pair.
    double dt = 0;
    {
      dem::Particles probe;
      const double r_min = 0.5 * scene.diameter_min;
      probe.Add({0, 0, 0}, r_min, scene.particle_material.density, kBulk);
      probe.Add({4 * scene.diameter_max, 0, 0}, r_min, scene.particle_material.density, kBulk);
      dem::Walls none;
      const auto bounds =
          dem::ComputeTimeStepBounds(probe, materials, none, scene.time.max_expected_speed, 1.0);
      dt = scene.time.step.value_or(scene.time.step_fraction * bounds.bound);
    }
    dem::SimulationOptions o;
    o.time_step = dt;
    o.gravity = {0, 0, 0};
    o.threads = options.threads;
    o.cohesion = scene.cohesion_model;
    o.rolling = scene.rolling;
    o.drag = false;
    o.max_expected_speed = scene.time.max_expected_speed;
    o.force_time_step = scene.time.force;
    o.periodic.x = {true, 0.0, length_};
    o.periodic.y = {true, 0.0, length_};
    o.allow_initial_overlap = bulk_and_top != nullptr;
    sim_ = std::make_unique<dem::Simulation>(std::move(materials), o);
    dem::Particles& p = sim_->particles();
    const double rho = scene.particle_material.density;

    if (bulk_and_top == nullptr) {
      // Bottom layer (centres at z = 0), bulk inserted loose above it, top layer above the bulk.
      const auto layer = JammedMonolayer(length_, d, scene.cell.seed * 7919 + 17);
      const double vp = kPi / 6.0 * MeanCube(scene.diameter_min, scene.diameter_max);
      const std::size_t count =
          scene.cell.count > 0
              ? scene.cell.count
              : static_cast<std::size_t>(std::lround(kTargetSolidFraction * area_ *
                                                     scene.cell.height_diameters * d / vp));
      const double h0 = double(count) * vp / (kInsertionSolidFraction * area_) + 2 * d;
      for (const auto& [x, y] : layer) AddGlued(p, {x, y, 0.0}, 0.5 * d, rho, kBottomGrain);
      dem::InsertionRegion region;
      region.lo = {0, 0, 0.5 * d};
      region.hi = {length_, length_, h0 - 0.5 * d};
      dem::InsertionOptions ins;
      ins.count = count;
      ins.radius_min = 0.5 * scene.diameter_min;
      ins.radius_max = 0.5 * scene.diameter_max;
      ins.density = rho;
      ins.material = kBulk;
      ins.seed = scene.cell.seed;
      ins.max_attempts = 5000;
      ins.periodic = o.periodic;
      const auto r = dem::InsertParticles(p, region, ins);
      if (r.inserted < count)
        throw Error(fmt::format("{}: only {} of {} particles fit the loose shear cell",
                                scene.source, r.inserted, count));
      const auto top_layer = JammedMonolayer(length_, d, scene.cell.seed * 7919 + 29);
      for (const auto& [x, y] : top_layer) AddGlued(p, {x, y, h0}, 0.5 * d, rho, kTopGrain);
    } else {
      // Wall test: the bulk and the lid of a consolidated cell on a flat plane of wall material.
      const dem::Particles& q = *bulk_and_top;
      double z_min = 1e300;
      for (std::size_t i = 0; i < q.size(); ++i)
        if (q.material[i] == kBulk) z_min = std::min(z_min, q.z[i] - q.radius[i]);
      for (std::size_t i = 0; i < q.size(); ++i) {
        if (q.material[i] == kBottomGrain) continue;
        const dem::Vec3 x{q.x[i], q.y[i], q.z[i] - z_min};
        if (q.material[i] == kTopGrain)
          AddGlued(p, x, q.radius[i], rho, kTopGrain);
        else
          p.Add(x, q.radius[i], rho, kBulk, q.Velocity(i), q.AngularVelocity(i));
      }
      sim_->walls().Add(dem::PlaneWall{{0, 0, 0}, {0, 0, 1}, kWall}, "wall material plane");
    }
    sim_->Initialize();
    for (std::size_t i = 0; i < p.size(); ++i) (p.material[i] == kBulk ? bulk_ : grains_) += 1;
    RefreshIndices();
    forces_ = MeasureForces();
    for (auto i : top_) lid_mass_ += p.mass[i];
  }

  dem::Simulation& sim() { return *sim_; }
  void Save(CheckpointFile& f) const { sim_->SaveState(f); }
  void Restore(const CheckpointFile& f) {
    sim_->RestoreState(f);
    indexed_ = false;  // the particle order of the saved state
    RefreshIndices();
    forces_ = MeasureForces();
    lid_vz_ = sim_->particles().vz[top_.front()];
  }
  std::size_t bulk() const { return bulk_; }
  std::size_t grains() const { return grains_; }
  double length() const { return length_; }
  double particle_steps() const { return particle_steps_; }

  double Gap() {
    RefreshIndices();
    const auto& p = sim_->particles();
    double zt = 0, zb = 0;
    for (auto i : top_) zt += p.z[i];
    for (auto i : bottom_) zb += p.z[i];
    zt /= double(top_.size());
    zb = bottom_.empty() ? 0.0 : zb / double(bottom_.size());
    return zt - zb;
  }

  struct ServoParameters {
    double time = 0;     ///< tau_s: servo_wave_times wave transit times [s]
    double damping = 0;  ///< c of the lid [N s/m]
  };
  /// The lid at normal stress sigma: its relaxation time and damping (header: the servo).
  ServoParameters Servo(double sigma) {
    const auto& m = scene_.particle_material;
    const double y_eff = m.youngs_modulus / (2.0 * (1.0 - m.poisson_ratio * m.poisson_ratio));
    const double r_eff = 0.25 * d_, r = 0.5 * d_;
    const double f = sigma * d_ * d_;
    double delta = std::pow(3.0 * f / (4.0 * y_eff * std::sqrt(r_eff)), 2.0 / 3.0);
    // sjkr: the cohesive equilibrium overlap k pi R delta = 4/3 Y* sqrt(R*) delta^1.5 stiffens
    // the contacts beyond the load's share.
    const double k = scene_.particle_particle.cohesion_energy_density;
    if (scene_.cohesion_model != dem::CohesionChoice::kNone && k > 0) {
      const double s = 3.0 * kPi * k * r / (4.0 * y_eff * std::sqrt(r_eff));
      delta += s * s;
    }
    const double kn = 2.0 * y_eff * std::sqrt(r_eff * delta);
    const double modulus = kn / d_;
    const double h = Gap();
    const double wave = h * std::sqrt(kTargetSolidFraction * m.density / modulus);
    ServoParameters sp;
    sp.time = std::max(scene_.procedure.servo_wave_times * wave, 200.0 * sim_->options().time_step);
    const double stiffness = modulus / h * area_;  // N/m of the sample under the lid
    sp.damping = 2.0 * scene_.procedure.servo_damping_ratio * std::sqrt(stiffness * lid_mass_);
    return sp;
  }

  struct Phase {
    std::string label;
    double sigma = 0;        // target [Pa]
    double speed = 0;        // shear speed [m/s]
    std::int64_t steps = 0;  // at most
    bool record = false;
    bool until_settled = false;  // stop once sigma is held (consolidation)
  };

  /// Runs a phase with the servo on; returns the recorded samples.
  std::vector<ShearSample> Run(const Phase& ph) {
    const ServoParameters servo = Servo(ph.sigma);
    const double tau_s = servo.time;
    const double dt = sim_->options().time_step;
    const double h0 = Gap();
    const double strain_per_step = ph.speed * dt / h0;
    std::int64_t block = 1;
    const ShearProcedure& pr = scene_.procedure;
    if (ph.record && strain_per_step > 0)
      block = std::max<std::int64_t>(
          1, BoundedSteps(1.0 / (pr.samples_per_strain * strain_per_step), scene_.source,
                          "procedure.inertial_number", pr.inertial_number, "one sample's strain"));
    else
      block = std::max<std::int64_t>(
          1, BoundedSteps(0.25 * tau_s / dt, scene_.source, "procedure.servo_wave_times",
                          pr.servo_wave_times, "a quarter servo time"));
    const double cap = scene_.procedure.compaction_speed;
    std::vector<ShearSample> out;
    double displacement = 0, t = 0;
    double sum_sigma = 0, sum_tau = 0;
    std::int64_t in_block = 0, held = 0;
    bool engaged = false;
    const std::int64_t hold_steps =
        BoundedSteps(2.0 * tau_s / dt, scene_.source, "procedure.servo_wave_times",
                     pr.servo_wave_times, "holding the load for two servo times");
    const std::int64_t min_steps =
        BoundedSteps(3.0 * tau_s / dt, scene_.source, "procedure.servo_wave_times",
                     pr.servo_wave_times, "three servo times");
    auto& p = sim_->particles();
    for (std::int64_t s = 0; s < ph.steps; ++s) {
      RefreshIndices();
      const double sigma_top = forces_.top.z / area_;
      // Consolidation of the loose fill: the lid comes down at the cap speed until the load is
      // first felt (a fifth of the target), then the proportional servo takes over.
      if (ph.until_settled && !engaged && sigma_top >= 0.2 * ph.sigma) engaged = true;
      // The lid: a damped mass (the grains' mass) under the target load, integrated here
      // (semi-implicit Euler), as the dead-weight lid of a Jenike cell plus a damper.
      if (ph.until_settled && !engaged) {
        lid_vz_ = -cap;
      } else {
        const double force = sigma_top * area_ - ph.sigma * area_ - servo.damping * lid_vz_;
        lid_vz_ = std::clamp(lid_vz_ + dt * force / lid_mass_, -cap, cap);
      }
      const double vz = lid_vz_;
      for (auto i : top_) {
        p.vx[i] = ph.speed;
        p.vy[i] = 0.0;
        p.vz[i] = vz;
      }
      sim_->Step(1);
      particle_steps_ += double(p.size());
      displacement += ph.speed * dt;
      t += dt;
      RefreshIndices();
      forces_ = MeasureForces();
      const double sigma =
          two_sided_ ? 0.5 * (forces_.top.z - forces_.bottom.z) / area_ : forces_.top.z / area_;
      const double tau =
          two_sided_ ? 0.5 * (forces_.bottom.x - forces_.top.x) / area_ : -forces_.top.x / area_;
      sum_sigma += sigma;
      sum_tau += tau;
      if (++in_block == block) {
        if (options_.stop_requested != nullptr && options_.stop_requested->load())
          throw Interrupted("shear test stopped (" + ph.label + ")");
        const double ms = sum_sigma / double(block), mt = sum_tau / double(block);
        const double gap = Gap();
        if (ph.record) out.push_back({t, displacement, displacement / h0, ms, mt, gap});
        if (ph.until_settled) {
          held = std::abs(ms - ph.sigma) < 0.03 * ph.sigma && std::abs(vz) < 0.01 * cap
                     ? held + block
                     : 0;
          if (s + 1 >= min_steps && held >= hold_steps) break;
        }
        sum_sigma = sum_tau = 0;
        in_block = 0;
      }
    }
    return out;
  }

  /// Bulk density of the middle slab (1.5 d from each layer's centre plane) [kg/m^3].
  double BulkDensity() {
    const double h = Gap();
    RefreshIndices();
    const auto& p = sim_->particles();
    double zb = 0;
    for (auto i : bottom_) zb += p.z[i];
    zb = bottom_.empty() ? 0.0 : zb / double(bottom_.size());
    const double a = zb + 1.5 * d_, b = zb + h - 1.5 * d_;
    if (!(b > a)) return 0.0;
    double v = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.material[i] == kBulk) v += SphereSlabVolume(p.z[i], p.radius[i], a, b);
    return scene_.particle_material.density * v / (area_ * (b - a));
  }

 private:
  static double MeanCube(double a, double b) {  // mean of d^3 for d uniform in [a, b]
    return a == b ? a * a * a : (b * b * b * b - a * a * a * a) / (4.0 * (b - a));
  }
  static void AddGlued(dem::Particles& p, const dem::Vec3& x, double r, double rho,
                       std::uint16_t material) {
    const std::size_t i = p.Add(x, r, rho, material);
    // Prescribed motion: kicks leave the velocity as set (gravity is off). Not exactly 0, which
    // checkpoints refuse; 1e-200 keeps the kick's products normal doubles (no subnormal slowdown)
    // and the velocity is set again before every step anyway.
    p.inv_mass[i] = 1e-200;
    p.inv_inertia[i] = 1e-200;
  }
  void RefreshIndices() {
    const auto& st = sim_->statistics();
    if (indexed_ && st.sorts == sorts_) return;
    top_.clear();
    bottom_.clear();
    const auto& p = sim_->particles();
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.material[i] == kTopGrain) top_.push_back(i);
      if (p.material[i] == kBottomGrain) bottom_.push_back(i);
    }
    sorts_ = st.sorts;
    indexed_ = true;
  }
  LayerForces MeasureForces() const {
    const auto& p = sim_->particles();
    LayerForces f;
    for (auto i : top_) f.top = f.top + p.Force(i);
    for (auto i : bottom_) f.bottom = f.bottom + p.Force(i);
    return f;
  }

  const ShearCellScene& scene_;
  const ShearRunOptions& options_;
  std::unique_ptr<dem::Simulation> sim_;
  double d_ = 0, length_ = 0, area_ = 0;
  bool two_sided_ = true;
  std::vector<std::size_t> top_, bottom_;
  std::int64_t sorts_ = -1;
  bool indexed_ = false;
  LayerForces forces_;
  std::size_t bulk_ = 0, grains_ = 0;
  double particle_steps_ = 0;
  double lid_mass_ = 0;  // [kg]
  double lid_vz_ = 0;    // [m/s]
};

// Means of tau/sigma, sigma and tau over samples [a, b).
struct Window {
  double sigma = 0, tau = 0, ratio = 0;
};
Window Mean(const std::vector<ShearSample>& c, std::size_t a, std::size_t b) {
  Window w;
  if (b <= a) return w;
  for (std::size_t i = a; i < b; ++i) {
    w.sigma += c[i].sigma;
    w.tau += c[i].tau;
  }
  w.sigma /= double(b - a);
  w.tau /= double(b - a);
  w.ratio = w.sigma > 0 ? w.tau / w.sigma : 0.0;
  return w;
}

// The steps that shear `strain` at `speed`, refused with `key` (the strain's or, by default, the
// inertial number's, which sets the speed) when beyond the bound.
std::int64_t StepsFor(double strain, double gap, double speed, double dt,
                      const ShearCellScene& scene, const char* key = "procedure.inertial_number",
                      double value = std::nan("")) {
  if (std::isnan(value)) value = scene.procedure.inertial_number;
  return std::max<std::int64_t>(
      1, BoundedSteps(strain * gap / (speed * dt), scene.source, key, value,
                      fmt::format("shearing a strain of {:g}", strain).c_str()));
}

// Every phase's step count, checked before the first DEM step: a shear phase's count does not
// depend on the gap (V is proportional to it) and the servo times shrink as the fill settles, so
// the loose cell gives a bound, and a tiny I or a huge time is refused at once, not hours later.
void CheckPhaseSteps(Cell& cell, const ShearCellScene& scene, double dt) {
  const ShearProcedure& pr = scene.procedure;
  const double d = scene.MeanDiameter(), rho = scene.particle_material.density;
  const double gap = cell.Gap();
  BoundedSteps(pr.max_consolidation_time / dt, scene.source, "procedure.max_consolidation_time",
               pr.max_consolidation_time, "consolidating");
  std::vector<double> stresses = pr.wall_stresses;
  for (double sigma_pre : pr.pre_shear_stresses)
    for (double f : pr.shear_fractions) stresses.push_back(f * sigma_pre);
  for (double sigma : stresses) {
    const double tau_s = cell.Servo(sigma).time;
    BoundedSteps(3.0 * tau_s / dt, scene.source, "procedure.servo_wave_times", pr.servo_wave_times,
                 "three servo times");
    BoundedSteps(pr.relax_servo_times * tau_s / dt, scene.source, "procedure.relax_servo_times",
                 pr.relax_servo_times, "relaxing the servo");
    const double speed = ShearSpeedForInertialNumber(pr.inertial_number, gap, d, rho, sigma);
    StepsFor(1.0, gap, speed, dt, scene);  // a unit strain: the rate alone
    StepsFor(pr.pre_shear_strain, gap, speed, dt, scene, "procedure.pre_shear_strain",
             pr.pre_shear_strain);
    StepsFor(pr.failure_strain, gap, speed, dt, scene, "procedure.failure_strain",
             pr.failure_strain);
    StepsFor(pr.wall_strain_per_point, gap, speed, dt, scene, "wall_test.strain_per_point",
             pr.wall_strain_per_point);
  }
}

}  // namespace

bool ShearCellGeometry::IsValid(std::string* error) const {
  return Check(
             error, width_diameters >= 4.0, "cell.width", width_diameters,
             "must be >= 4 particle diameters (periodic box: three neighbour cells of d + skin)") &&
         Check(error, height_diameters >= 4.0 && height_diameters <= 200.0, "cell.height",
               height_diameters, "must be in [4, 200] particle diameters") &&
         Check(error, count <= 2000000, "cell.count", count, "must be <= 2e6") &&
         // The count the size implies is bounded as an explicit count is: a width of 700 d made
         // 5.6e6 grains and ran until stopped.
         Check(error, ImpliedCount(width_diameters, height_diameters) <= kMaxParticles,
               "cell.width", width_diameters,
               "with cell.height this cell holds more than 2e6 particles (0.6 w^2 h / (pi/6))") &&
         // An explicit count must fill the minimum height of 4 d (a count of 1 "measured" tau < 0).
         Check(
             error, count == 0 || double(count) >= ImpliedCount(width_diameters, 4.0), "cell.count",
             count,
             "must fill at least 4 particle diameters of the cell (0.6 w^2 4 / (pi/6) particles)");
}

bool ShearProcedure::IsValid(std::string* error) const {
  if (!Check(error, !pre_shear_stresses.empty() && IncreasingPositive(pre_shear_stresses),
             "procedure.pre_shear_stresses", pre_shear_stresses.size(),
             "at least one level; stresses > 0 [Pa] and strictly increasing"))
    return false;
  if (!Check(error,
             shear_fractions.size() >= 2 && IncreasingPositive(shear_fractions) &&
                 shear_fractions.back() < 1.0,
             "procedure.shear_fractions", shear_fractions.size(),
             "at least two fractions of sigma_pre, strictly increasing in (0, 1)"))
    return false;
  std::vector<double> wall(wall_stresses.rbegin(), wall_stresses.rend());
  return Check(error, inertial_number > 0, "procedure.inertial_number", inertial_number,
               "must be > 0") &&
         Check(error, max_inertial_number > 0, "procedure.max_inertial_number", max_inertial_number,
               "must be > 0") &&
         Check(error, allow_fast_shear || inertial_number <= max_inertial_number,
               "procedure.inertial_number", inertial_number,
               "must be <= max_inertial_number (1e-3: quasi-static); set allow_fast_shear = true "
               "to accept a "
               "faster, rate-dependent test") &&
         Check(error, pre_shear_strain > 0 && pre_shear_strain <= 20, "procedure.pre_shear_strain",
               pre_shear_strain, "must be in (0, 20]") &&
         Check(error, failure_strain > 0 && failure_strain <= 5, "procedure.failure_strain",
               failure_strain, "must be in (0, 5]") &&
         Check(error, samples_per_strain >= 10, "procedure.samples_per_strain", samples_per_strain,
               "must be >= 10") &&
         // Enough samples for what each phase's result is read from: the pre-shear and wall points
         // from the last quarter against the one before (8 samples), the peak from a running mean.
         Check(error, pre_shear_strain * samples_per_strain >= 8, "procedure.pre_shear_strain",
               pre_shear_strain,
               "must give at least 8 samples at samples_per_strain (the steady point compares the "
               "last two quarters)") &&
         Check(error, failure_strain * samples_per_strain >= smoothing_samples,
               "procedure.failure_strain", failure_strain,
               "must give at least smoothing_samples samples at samples_per_strain (the peak is "
               "read from their running mean)") &&
         Check(error, wall.empty() || wall_strain_per_point * samples_per_strain >= 8,
               "wall_test.strain_per_point", wall_strain_per_point,
               "must give at least 8 samples at samples_per_strain (the steady point compares the "
               "last two quarters)") &&
         Check(error, smoothing_samples >= 1, "procedure.smoothing_samples", smoothing_samples,
               "must be >= 1") &&
         Check(error, servo_wave_times >= 2, "procedure.servo_wave_times", servo_wave_times,
               "must be >= 2") &&
         Check(error, servo_damping_ratio > 0, "procedure.servo_damping_ratio", servo_damping_ratio,
               "must be > 0") &&
         Check(error, relax_servo_times >= 1, "procedure.relax_servo_times", relax_servo_times,
               "must be >= 1") &&
         Check(error, compaction_speed > 0, "procedure.compaction_speed", compaction_speed,
               "must be > 0 [m/s]") &&
         Check(error, max_consolidation_time > 0, "procedure.max_consolidation_time",
               max_consolidation_time, "must be > 0 [s]") &&
         Check(error, wall.empty() || IncreasingPositive(wall), "wall_test.stresses",
               wall_stresses.size(),
               "wall normal stresses > 0 [Pa], strictly decreasing (the order of a Jenike wall "
               "test)") &&
         Check(error, wall_strain_per_point > 0, "wall_test.strain_per_point",
               wall_strain_per_point, "must be > 0");
}

bool ShearCellScene::IsValid(std::string* error) const {
  return particle_material.IsValid(error) && wall_material.IsValid(error) &&
         particle_particle.IsValid(error) && particle_wall.IsValid(error) && time.IsValid(error) &&
         cell.IsValid(error) && procedure.IsValid(error) &&
         Check(error, diameter_min > 0 && diameter_max >= diameter_min, "particles.diameter",
               diameter_min, "diameters > 0, diameter_max >= diameter_min") &&
         Check(error, diameter_max <= 1.5 * diameter_min, "particles.diameter_max", diameter_max,
               "must be <= 1.5 diameter_min (the glued layers have the mean diameter)");
}

ShearCellScene MakeShearCellScene(const HopperScene& scene, const ShearCellGeometry& cell,
                                  const ShearProcedure& procedure) {
  ShearCellScene s;
  s.name = scene.name + " shear cell";
  s.hopper_scene = scene.source;
  s.particle_material = scene.materials.at(scene.MaterialIndex(scene.particles.material));
  s.wall_material = scene.materials.at(scene.MaterialIndex(scene.wall_material));
  s.diameter_min = scene.particles.diameter_min;
  s.diameter_max = scene.particles.diameter_max;
  s.particle_particle = scene.particle_particle;
  s.particle_wall = scene.particle_wall;
  s.cohesion_model = scene.cohesion_model;
  s.rolling = scene.rolling;
  s.time = scene.time;
  s.cell = cell;
  s.procedure = procedure;
  return s;
}

double InertialNumber(double shear_rate, double diameter, double particle_density, double sigma) {
  return shear_rate * diameter * std::sqrt(particle_density / sigma);
}

double ShearSpeedForInertialNumber(double inertial_number, double gap, double diameter,
                                   double particle_density, double sigma) {
  return inertial_number * gap / (diameter * std::sqrt(particle_density / sigma));
}

ShearTestResult RunShearTests(const ShearCellScene& scene, const ShearRunOptions& options) {
  RequireValid(scene);
  const auto start = std::chrono::steady_clock::now();
  const ShearProcedure& pr = scene.procedure;
  const double d = scene.MeanDiameter(), rho = scene.particle_material.density;
  ShearTestResult result;
  result.name = scene.name;
  if (pr.inertial_number > pr.max_inertial_number)
    result.warnings.push_back(
        fmt::format("inertial number {:.3g} above the quasi-static limit {:.3g} "
                    "(allow_fast_shear): the shear stresses "
                    "include a rate-dependent part (mu(I) rheology, Jop et al. 2006: about +0.26 "
                    "I/(I + 0.28) in tau/sigma)",
                    pr.inertial_number, pr.max_inertial_number));
  const auto say = [&](const std::string& line) {
    if (options.progress) options.progress(line);
  };

  Cell cell(scene, options, false, nullptr);
  dem::Simulation& sim = cell.sim();
  const double dt = sim.options().time_step;
  result.bulk_particles = cell.bulk();
  result.wall_grains = cell.grains();
  result.cell_width = cell.length();
  result.time_step = dt;
  CheckPhaseSteps(cell, scene, dt);

  const auto shear = [&](ShearRun& run, double sigma, double strain) {
    const double gap = cell.Gap();
    run.sigma_target = sigma;
    run.shear_speed = ShearSpeedForInertialNumber(pr.inertial_number, gap, d, rho, sigma);
    run.inertial_number = InertialNumber(run.shear_speed / gap, d, rho, sigma);
    result.max_inertial_number = std::max(result.max_inertial_number, run.inertial_number);
    const std::int64_t steps = StepsFor(strain, gap, run.shear_speed, dt, scene);
    run.curve = cell.Run({run.label, sigma, run.shear_speed, steps, true, false});
    run.steps += steps;
  };
  const auto relax = [&](ShearRun& run, double sigma) {
    const double tau_s = cell.Servo(sigma).time;
    const std::int64_t steps =
        BoundedSteps(pr.relax_servo_times * tau_s / dt, scene.source, "procedure.relax_servo_times",
                     pr.relax_servo_times, "relaxing the servo");
    cell.Run({run.label + " relax", sigma, 0.0, steps, false, false});
    run.steps += steps;
  };

  // Consolidation of the loose fill at the first pre-shear stress.
  {
    const double sigma = pr.pre_shear_stresses.front();
    say(fmt::format("consolidating {} particles at {:.4g} Pa", cell.bulk(), sigma));
    cell.Run({"consolidation", sigma, 0.0,
              BoundedSteps(pr.max_consolidation_time / dt, scene.source,
                           "procedure.max_consolidation_time", pr.max_consolidation_time,
                           "consolidating"),
              false, true});
  }

  for (std::size_t level = 0; level < pr.pre_shear_stresses.size(); ++level) {
    const double sigma_pre = pr.pre_shear_stresses[level];
    ShearLevelResult lr;
    ShearRun& pre = lr.pre_shear;
    pre.label = fmt::format("level{}_pre_shear", level + 1);
    say(fmt::format("level {}: pre-shear at {:.4g} Pa", level + 1, sigma_pre));
    relax(pre, sigma_pre);
    shear(pre, sigma_pre, pr.pre_shear_strain);
    {
      const std::size_t n = pre.curve.size(), q = n / 4;
      const Window last = Mean(pre.curve, n - q, n), before = Mean(pre.curve, n - 2 * q, n - q);
      pre.sigma = last.sigma;
      pre.tau = last.tau;
      pre.steady_drift = last.ratio > 0 ? std::abs(last.ratio - before.ratio) / last.ratio : 1.0;
      pre.bulk_density = cell.BulkDensity();
      if (pre.steady_drift > 0.05)
        result.warnings.push_back(
            fmt::format("level {}: the pre-shear did not reach a steady state (tau/sigma changed "
                        "by {:.1f} % over the last "
                        "quarter of {} strain); raise pre_shear_strain",
                        level + 1, 100 * pre.steady_drift, pr.pre_shear_strain));
    }
    CheckpointFile state;
    cell.Save(state);
    for (std::size_t k = 0; k < pr.shear_fractions.size(); ++k) {
      cell.Restore(state);
      ShearRun run;
      run.label = fmt::format("level{}_shear{}", level + 1, k + 1);
      const double sigma = pr.shear_fractions[k] * sigma_pre;
      say(fmt::format("level {}: shear to failure at {:.4g} Pa", level + 1, sigma));
      relax(run, sigma);
      run.bulk_density = cell.BulkDensity();
      shear(run, sigma, pr.failure_strain);
      // Peak of the running mean of tau; sigma is the running mean at the same place.
      const auto& c = run.curve;
      const std::size_t w = std::max<std::size_t>(1, std::size_t(pr.smoothing_samples));
      double best = -1e300;
      std::size_t best_i = 0;
      for (std::size_t i = 0; i + w <= c.size(); ++i) {
        const Window m = Mean(c, i, i + w);
        if (m.tau > best) {
          best = m.tau;
          best_i = i;
          run.sigma = m.sigma;
          run.tau = m.tau;
          run.peak_strain = c[i + w / 2].strain;
        }
      }
      run.peak_inside = best_i + w < c.size() * 9 / 10;
      if (!run.peak_inside)
        result.warnings.push_back(
            fmt::format("{}: the shear stress was still rising at the end ({} strain): the peak is "
                        "a lower bound; raise "
                        "failure_strain",
                        run.label, pr.failure_strain));
      lr.shear.push_back(std::move(run));
    }
    cell.Restore(state);
    result.levels.push_back(std::move(lr));
  }

  if (!pr.wall_stresses.empty()) {
    // Wall test on the last pre-sheared sample moved onto a plane of the wall material.
    Cell wall(scene, options, true, &sim.particles());
    for (std::size_t k = 0; k < pr.wall_stresses.size(); ++k) {
      const double sigma = pr.wall_stresses[k];
      ShearRun run;
      run.label = fmt::format("wall{}", k + 1);
      say(fmt::format("wall test at {:.4g} Pa", sigma));
      const double gap = wall.Gap();
      run.sigma_target = sigma;
      run.shear_speed = ShearSpeedForInertialNumber(pr.inertial_number, gap, d, rho, sigma);
      run.inertial_number = InertialNumber(run.shear_speed / gap, d, rho, sigma);
      result.max_inertial_number = std::max(result.max_inertial_number, run.inertial_number);
      const double tau_s = wall.Servo(sigma).time;
      const std::int64_t relax_steps =
          BoundedSteps(pr.relax_servo_times * tau_s / dt, scene.source,
                       "procedure.relax_servo_times", pr.relax_servo_times, "relaxing the servo");
      wall.Run({run.label + " relax", sigma, 0.0, relax_steps, false, false});
      const std::int64_t steps =
          StepsFor(pr.wall_strain_per_point, gap, run.shear_speed, dt, scene);
      run.curve = wall.Run({run.label, sigma, run.shear_speed, steps, true, false});
      run.steps = relax_steps + steps;
      const std::size_t n = run.curve.size(), h = n / 2;
      const Window last = Mean(run.curve, h, n), q3 = Mean(run.curve, h, h + h / 2);
      const Window q4 = Mean(run.curve, h + h / 2, n);
      run.sigma = last.sigma;
      run.tau = last.tau;
      run.steady_drift = q4.ratio > 0 ? std::abs(q4.ratio - q3.ratio) / q4.ratio : 1.0;
      run.bulk_density = wall.BulkDensity();
      result.wall.push_back(std::move(run));
    }
    result.particle_steps += wall.particle_steps();
  }
  result.particle_steps += cell.particle_steps();
  result.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace silo::hopper
