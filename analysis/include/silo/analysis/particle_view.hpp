// A read-only view of particle arrays for the measurement code (meters, coarse-graining, VTK).
// It decouples measuring from the solver's storage: anything with per-particle arrays of the same
// length can be measured. Positions [m], velocities [m/s], angular velocities [rad/s], radius [m],
// mass [kg]; ids are persistent particle ids. The hopper axis is the z axis, flow goes towards -z.
#pragma once

#include <cstdint>
#include <span>

namespace silo::analysis {

struct ParticleView {
  std::span<const double> x, y, z;
  std::span<const double> vx, vy, vz;
  std::span<const double> radius;
  std::span<const double> mass;
  std::span<const std::uint32_t> id;
  // Optional (empty spans allowed): used by the VTK writer only.
  std::span<const double> wx, wy, wz;
  std::span<const std::uint32_t> contacts;

  std::size_t size() const { return radius.size(); }
  /// Throws silo::Error if the mandatory spans differ in length or optional ones are partial.
  void Validate() const;
};

/// The view of any structure-of-arrays particle store with vectors named x, y, z, vx, vy, vz,
/// radius, mass, id, wx, wy, wz (the solver's dem::Particles, a LIGGGHTS dump frame), so that each
/// store needs no conversion code of its own.
template <class Arrays>
ParticleView ViewOfArrays(const Arrays& a) {
  ParticleView v;
  v.x = a.x;
  v.y = a.y;
  v.z = a.z;
  v.vx = a.vx;
  v.vy = a.vy;
  v.vz = a.vz;
  v.radius = a.radius;
  v.mass = a.mass;
  v.id = a.id;
  v.wx = a.wx;
  v.wy = a.wy;
  v.wz = a.wz;
  return v;
}

}  // namespace silo::analysis
