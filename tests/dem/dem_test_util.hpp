// Helpers shared by the DEM tests: materials and small scenes.
#pragma once

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "silo/dem/simulation.hpp"

namespace silo::dem::testing {

inline Material MakeMaterial(double E, double nu, double rho) { return {"m", E, nu, rho}; }

inline PairProperties MakePair(double e, double mu, double k = 0.0) {
  PairProperties p;
  p.restitution = e;
  p.friction = mu;
  p.cohesion_energy_density = k;
  return p;
}

/// Table with one particle material (id 0) and a wall material (id 1).
inline MaterialTable MakeTable(const Material& particle, const Material& wall,
                               const PairProperties& pp, const PairProperties& pw) {
  MaterialTable t;
  t.Add(particle, pp);
  t.Add(wall, pp);
  t.SetPair(0, 0, pp);
  t.SetPair(0, 1, pw);
  t.SetPair(1, 1, pp);
  return t;
}

/// Largest |F_a - F_b| over the particles, matched by persistent id (a fast path re-orders
/// them); *scale gets the largest |F_a|.
inline double MaxForceDifference(const Simulation& a, const Simulation& b, double* scale) {
  // Compare by persistent id (the fast path reorders particles).
  std::vector<std::size_t> index_b(b.particles().next_id, 0);
  for (std::size_t i = 0; i < b.particles().size(); ++i) index_b[b.particles().id[i]] = i;
  double diff = 0.0;
  *scale = 0.0;
  for (std::size_t i = 0; i < a.particles().size(); ++i) {
    const std::size_t j = index_b[a.particles().id[i]];
    diff = std::max(diff, Norm(a.particles().Force(i) - b.particles().Force(j)));
    *scale = std::max(*scale, Norm(a.particles().Force(i)));
  }
  return diff;
}

inline SimulationOptions NoGravity(double dt) {
  SimulationOptions o;
  o.time_step = dt;
  o.gravity = {0, 0, 0};
  o.watchdog.max_overlap_fraction = 0.5;
  return o;
}

/// Steps until `done(sim)` or max_steps; returns the steps taken.
template <class Done>
std::int64_t RunUntil(Simulation& sim, std::int64_t max_steps, Done done) {
  std::int64_t s = 0;
  while (s < max_steps && !done(sim)) {
    sim.Step(1);
    ++s;
  }
  return s;
}

}  // namespace silo::dem::testing
