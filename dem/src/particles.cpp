#include "silo/dem/particles.hpp"

#include <cmath>

#include "silo/core/constants.hpp"
#include "silo/core/error.hpp"

namespace silo::dem {

namespace {
template <class P, class F>
void ForEachArray(P& p, F&& f) {
  for (auto* a : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz, &p.fx, &p.fy, &p.fz,
                  &p.tx, &p.ty, &p.tz, &p.radius, &p.mass, &p.inv_mass, &p.inv_inertia})
    f(*a);
  f(p.id);
  f(p.material);
}
}  // namespace

std::size_t Particles::Add(const Vec3& position, double r, double density, std::uint16_t mat,
                           const Vec3& velocity, const Vec3& angular_velocity) {
  if (!(r > 0.0) || !std::isfinite(r))
    throw InvalidParameters("particle radius = " + std::to_string(r) + ": must be > 0 [m]");
  if (!(density > 0.0) || !std::isfinite(density))
    throw InvalidParameters("particle density = " + std::to_string(density) +
                            ": must be > 0 [kg/m^3]");
  if (!std::isfinite(position.x) || !std::isfinite(position.y) || !std::isfinite(position.z))
    throw InvalidParameters("particle position: must be finite [m]");
  const double m = density * 4.0 / 3.0 * kPi * r * r * r;
  x.push_back(position.x);
  y.push_back(position.y);
  z.push_back(position.z);
  vx.push_back(velocity.x);
  vy.push_back(velocity.y);
  vz.push_back(velocity.z);
  wx.push_back(angular_velocity.x);
  wy.push_back(angular_velocity.y);
  wz.push_back(angular_velocity.z);
  for (auto* a : {&fx, &fy, &fz, &tx, &ty, &tz}) a->push_back(0.0);
  radius.push_back(r);
  mass.push_back(m);
  inv_mass.push_back(1.0 / m);
  inv_inertia.push_back(1.0 / (0.4 * m * r * r));
  id.push_back(next_id++);
  material.push_back(mat);
  return size() - 1;
}

void Particles::Permute(const std::vector<std::uint32_t>& order) {
  ForEachArray(*this, [&](auto& a) {
    auto copy = a;
    for (std::size_t k = 0; k < order.size(); ++k) a[k] = copy[order[k]];
  });
}

void Particles::Compact(const std::vector<std::uint8_t>& keep) {
  ForEachArray(*this, [&](auto& a) {
    std::size_t k = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (keep[i]) a[k++] = a[i];
    a.resize(k);
  });
}

double Particles::KineticEnergy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < size(); ++i) {
    e += 0.5 * mass[i] * (vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i]);
    e += 0.5 / inv_inertia[i] * (wx[i] * wx[i] + wy[i] * wy[i] + wz[i] * wz[i]);
  }
  return e;
}

Vec3 Particles::LinearMomentum() const {
  Vec3 p;
  for (std::size_t i = 0; i < size(); ++i) p += mass[i] * Velocity(i);
  return p;
}

Vec3 Particles::AngularMomentum() const {
  Vec3 l;
  for (std::size_t i = 0; i < size(); ++i)
    l += mass[i] * Cross(Position(i), Velocity(i)) + (1.0 / inv_inertia[i]) * AngularVelocity(i);
  return l;
}

double Particles::TotalMass() const {
  double m = 0.0;
  for (double mi : mass) m += mi;
  return m;
}

void Particles::ShrinkToFit() {
  ForEachArray(*this, [](auto& a) { a.shrink_to_fit(); });
}

std::size_t Particles::MemoryBytes() const {
  std::size_t b = 0;
  ForEachArray(*this, [&](const auto& a) {
    b += a.capacity() * sizeof(typename std::decay_t<decltype(a)>::value_type);
  });
  return b;
}

}  // namespace silo::dem
