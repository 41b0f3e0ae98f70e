// The plane-flow slot hopper's parts for BuildHopper (private to hopper/): two inclined plane
// strips at +-theta from the vertical rising from the slot |x| < b/2 at z = 0, vertical strips
// above, the plug strip at z = 0, the periodic box along y, and the fill in staircase boxes that
// keep every sphere off the inclined walls. The strips start (s = 0) at the outlet, so their
// start edges are the outlet edges that OpenOutlet switches on.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "silo/dem/insertion.hpp"
#include "silo/dem/periodic.hpp"
#include "silo/dem/walls.hpp"
#include "silo/hopper/scene.hpp"

namespace silo::hopper::slot {

/// Volume of the slot between z = 0 and z = h over the depth [m^3].
double Volume(const HopperGeometry& g, double h);
/// Periodic along y over [-depth/2, depth/2).
dem::PeriodicOptions PeriodicBox(const HopperGeometry& g);
/// Adds the inclined strips (outlet edges off) and the plug strip; returns the plug.
dem::OutletPlug AddConvergingWallsAndPlug(dem::Walls& walls, const HopperGeometry& g, double r_max,
                                          std::uint16_t material);
/// Adds the vertical strips from the top of the converging section to wall_top [m].
void AddVerticalWalls(dem::Walls& walls, const HopperGeometry& g, double wall_top,
                      std::uint16_t material);
/// Inserts up to `count` particles below `top` [m], in layers of boxes two diameters high, each
/// narrowed so that its spheres clear the inclined walls; then in boxes of the vertical section
/// above until all are in (at most 80 more). Returns how many were inserted; *top becomes the top
/// of the last region used [m]; *stopped is set if ins.stop_requested stopped it.
std::size_t Fill(dem::Particles& particles, const HopperGeometry& g, dem::InsertionOptions ins,
                 std::size_t count, double r_max, double* top, bool* stopped);
/// The two wall profiles (x, z) for VTK: left and right, each from the outlet to wall_top.
std::vector<std::vector<std::pair<double, double>>> WallProfiles(const HopperGeometry& g,
                                                                 double wall_top);

}  // namespace silo::hopper::slot
