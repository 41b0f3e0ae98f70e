// Particle source: random sequential insertion without overlaps into a region (a box or a
// vertical cone frustum / cylinder), seeded and therefore reproducible. Radii are drawn uniformly
// from [radius_min, radius_max]; each candidate is rejected if it overlaps (with a clearance) an
// existing particle or a new one, or leaves the region. Removal of particles that have left the
// domain is RemovalOptions in simulation.hpp. With periodic axes (InsertionOptions::periodic) the
// overlap check uses minimum images, so no particle overlaps another's periodic image, and along
// a periodic axis the sphere need not fit in the region: its centre is drawn in [lo, hi) of the
// region, which is then the periodic box.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include "silo/dem/particles.hpp"
#include "silo/dem/periodic.hpp"

namespace silo::dem {

struct InsertionRegion {
  enum class Shape { kBox, kFrustum };
  Shape shape = Shape::kBox;
  Vec3 lo{0, 0, 0}, hi{1, 1, 1};       ///< box corners [m]
  double axis_x = 0.0, axis_y = 0.0;   ///< frustum axis [m]
  double z_bottom = 0.0, z_top = 1.0;  ///< frustum height range [m]
  double r_bottom = 0.5, r_top = 0.5;  ///< frustum radii at z_bottom, z_top [m]
  bool IsValid(std::string* error) const;
};

struct InsertionOptions {
  std::size_t count = 100;      ///< particles to insert
  double radius_min = 0.25e-3;  ///< [m] (> 0)
  double radius_max = 0.25e-3;  ///< [m] (>= radius_min)
  double density = 2500.0;      ///< [kg/m^3] (> 0)
  std::uint16_t material = 0;
  double clearance = 0.0;  ///< minimum surface gap to other particles [m] (>= 0)
  std::uint64_t seed = 1;
  int max_attempts = 1000;   ///< candidates per particle before giving up (>= 1)
  Vec3 velocity;             ///< initial velocity [m/s]
  PeriodicOptions periodic;  ///< the simulation's periodic axes (box regions only)
  /// Read before each particle: set (SIGINT/SIGTERM), the insertion stops early (result.stopped).
  const std::atomic<bool>* stop_requested = nullptr;
  bool IsValid(std::string* error) const;
};

struct InsertionResult {
  std::size_t inserted = 0;
  std::size_t requested = 0;
  double mass = 0.0;     ///< inserted mass [kg]
  bool stopped = false;  ///< stopped by options.stop_requested
};

/// Inserts up to options.count spheres; returns how many fitted (the caller decides whether fewer
/// is an error). Throws InvalidParameters for invalid options.
InsertionResult InsertParticles(Particles& particles, const InsertionRegion& region,
                                const InsertionOptions& options);

}  // namespace silo::dem
