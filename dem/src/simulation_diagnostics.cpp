// Diagnostics of a DEM run that the time loop does not need: energies (the elastic energy of the
// Hertz normal spring, 8/15 E* sqrt(R*) delta^(5/2) per contact, Hertz 1882, normal_hertz.hpp;
// the gravitational potential -m g.x), the touching contacts, the memory held, and the state as
// CSV. Each reads the particle and contact state as the last step left it; tests and the energy
// balance checks use them (tests/dem/conservation_test.cpp).
#include <algorithm>

#include "silo/dem/simulation.hpp"

namespace silo::dem {

double Simulation::ElasticEnergy() const {
  const Particles& p = particles_;
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::uint32_t k = contacts_.pairs.offset[i]; k < contacts_.pairs.offset[i + 1]; ++k) {
      const std::uint32_t j = contacts_.pairs.partner[k];
      const double r = Norm(Separation(i, j));
      const double overlap = p.radius[i] + p.radius[j] - r;
      if (overlap <= 0.0) continue;
      const double reff = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
      e += NormalHertzTsuji::ElasticEnergy(
          overlap, reff, materials_.Pair(p.material[i], p.material[j]).youngs_eff);
    }
    for (std::uint32_t k = contacts_.walls.offset[i]; k < contacts_.walls.offset[i + 1]; ++k) {
      const Wall& w = walls_[contacts_.walls.partner[k]];
      const WallProximity q = w.Query(p.Position(i), p.radius[i]);
      if (!q.near) continue;
      e += NormalHertzTsuji::ElasticEnergy(p.radius[i] - q.distance, p.radius[i],
                                           materials_.Pair(p.material[i], w.material()).youngs_eff);
    }
  }
  return e;
}

double Simulation::GravitationalEnergy() const {
  const Particles& p = particles_;
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) e -= p.mass[i] * Dot(options_.gravity, p.Position(i));
  return e;
}

std::vector<std::array<std::uint32_t, 2>> Simulation::TouchingContacts() const {
  const Particles& p = particles_;
  std::vector<std::array<std::uint32_t, 2>> out;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::uint32_t k = contacts_.pairs.offset[i]; k < contacts_.pairs.offset[i + 1]; ++k) {
      const std::uint32_t j = contacts_.pairs.partner[k];
      if (Norm(Separation(i, j)) < p.radius[i] + p.radius[j])
        out.push_back({std::min(p.id[i], p.id[j]), std::max(p.id[i], p.id[j])});
    }
    for (std::uint32_t k = contacts_.walls.offset[i]; k < contacts_.walls.offset[i + 1]; ++k)
      if (walls_[contacts_.walls.partner[k]].Query(p.Position(i), p.radius[i]).near)
        out.push_back({p.id[i], 0xFFFF0000u + contacts_.walls.partner[k]});
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::size_t Simulation::MemoryBytes() const {
  std::size_t b = particles_.MemoryBytes() + contacts_.MemoryBytes() + lists_.MemoryBytes() +
                  slots_.capacity() * sizeof(StepSlot) + watchdog_.MemoryBytes();
  if (forces_) b += forces_->MemoryBytes();
  return b;
}

void Simulation::WriteState(const std::string& path) const {
  WriteSnapshotCsv({step_, time_, particles_}, path);
}

}  // namespace silo::dem
