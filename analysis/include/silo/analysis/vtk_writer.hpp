// VTK XML files that ParaView opens, written by the project (no VTK dependency):
//  - particle snapshots as .vtu (points + vertex cells) with radius, velocity, angular velocity,
//    contact count and id per particle (ParaView: Glyph filter, sphere, scale by radius);
//  - wall geometry as .vtp: surfaces of revolution around the z axis (cone frustum, cylinder,
//    hopper profile) given as a polyline (r, z); plane walls of a slot hopper as polylines (x, z)
//    extruded along y over the periodic depth;
//  - a .pvd collection that ties snapshots to simulated times.
// ASCII encoding with 9-10 significant digits: portable and diffable; every file is written
// atomically, so a killed run leaves complete files only.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "silo/analysis/particle_view.hpp"

namespace silo::analysis {

/// Writes a .vtu snapshot of the particles.
void WriteParticlesVtu(const std::string& path, const ParticleView& particles);

/// Writes a .vtp surface of revolution of the profile (r_k, z_k) [m] with `segments` facets.
void WriteRevolvedSurfaceVtp(const std::string& path,
                             const std::vector<std::pair<double, double>>& profile,
                             int segments = 64);

/// Writes a .vtp of plane walls unbounded along y (plane strips), each polyline (x_k, z_k) [m]
/// extruded from y_lo to y_hi [m] (the periodic box): one quad per polyline segment.
void WriteExtrudedProfilesVtp(const std::string& path,
                              const std::vector<std::vector<std::pair<double, double>>>& profiles,
                              double y_lo, double y_hi);
/// A .pvd time series: Add() records (time [s], file relative to the .pvd) and rewrites the file.
class PvdSeries {
 public:
  explicit PvdSeries(std::string path) : path_(std::move(path)) {}
  void Add(double time, const std::string& relative_file);
  const std::vector<std::pair<double, std::string>>& entries() const { return entries_; }

 private:
  std::string path_;
  std::vector<std::pair<double, std::string>> entries_;
};

}  // namespace silo::analysis
