// Spheres in structure-of-arrays storage: one contiguous array per component, so the force and
// integration loops stream through memory and vectorise. Each particle has a persistent id,
// assigned at insertion and never reused, that keys its contact history across neighbour-list
// rebuilds, spatial sorting and removal of other particles (contact_history.hpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "silo/dem/huge_page_allocator.hpp"
#include "silo/dem/vec3.hpp"

namespace silo::dem {

struct Particles {
  // Kinematics [m], [m/s], [rad/s]; force [N] and torque [N m] of the current step.
  // Columns (huge_page_allocator.hpp: on huge pages from 2 MiB, 262,144 particles).
  Column<double> x, y, z, vx, vy, vz, wx, wy, wz, fx, fy, fz, tx, ty, tz;
  Column<double> radius;       ///< R [m]
  Column<double> mass;         ///< m [kg]
  Column<double> inv_mass;     ///< 1/m [1/kg]
  Column<double> inv_inertia;  ///< 1/J, J = 2/5 m R^2 [1/(kg m^2)]
  Column<std::uint32_t> id;    ///< persistent id
  Column<std::uint16_t> material;

  std::size_t size() const { return radius.size(); }
  bool empty() const { return radius.empty(); }

  /// Appends a sphere of radius [m] and density [kg/m^3]; returns its index. Throws
  /// silo::InvalidParameters for a non-positive or non-finite radius or density.
  std::size_t Add(const Vec3& position, double radius, double density, std::uint16_t material,
                  const Vec3& velocity = {}, const Vec3& angular_velocity = {});

  Vec3 Position(std::size_t i) const { return {x[i], y[i], z[i]}; }
  Vec3 Velocity(std::size_t i) const { return {vx[i], vy[i], vz[i]}; }
  Vec3 AngularVelocity(std::size_t i) const { return {wx[i], wy[i], wz[i]}; }
  Vec3 Force(std::size_t i) const { return {fx[i], fy[i], fz[i]}; }
  Vec3 Torque(std::size_t i) const { return {tx[i], ty[i], tz[i]}; }
  void SetVelocity(std::size_t i, const Vec3& v) {
    vx[i] = v.x;
    vy[i] = v.y;
    vz[i] = v.z;
  }
  void SetAngularVelocity(std::size_t i, const Vec3& w) {
    wx[i] = w.x;
    wy[i] = w.y;
    wz[i] = w.z;
  }
  void SetPosition(std::size_t i, const Vec3& p) {
    x[i] = p.x;
    y[i] = p.y;
    z[i] = p.z;
  }

  /// Reorders all arrays: new index k holds old particle order[k].
  void Permute(const std::vector<std::uint32_t>& order);
  /// Removes the particles with keep[i] == 0, preserving order.
  void Compact(const std::vector<std::uint8_t>& keep);

  double KineticEnergy() const;  ///< translational + rotational [J]
  Vec3 LinearMomentum() const;   ///< [kg m/s]
  Vec3 AngularMomentum() const;  ///< about the origin, incl. spin [kg m^2/s]
  double TotalMass() const;      ///< [kg]
  /// Releases the arrays' spare capacity (Add() grows them by doubling: up to 2x the size).
  void ShrinkToFit();
  /// Bytes held by the arrays (capacity), for the memory-per-particle figure.
  std::size_t MemoryBytes() const;

  std::uint32_t next_id = 0;
};

}  // namespace silo::dem
