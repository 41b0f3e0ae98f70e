// A plane strip unbounded along y: the points p0 + s u + t e_y, s in [0, length], t any real,
// with u a unit vector in the x-z plane. The walls of a plane-flow (slot) hopper with periodic
// depth along y: translation-invariant along y, so they need no periodic images.
//
// The closest wall point of a centre p is its projection with s clamped to [0, length], so a
// sphere beyond an end touches that end's straight *edge* (a line along y) with the same kernel as
// the face, as the cone frustum's rims do (wall_cone_frustum.hpp). Each edge can be switched off
// where the strip meets another wall, so a corner is not counted twice; a slot hopper's inclined
// strips start (s = 0) at the outlet, and that start edge is the outlet edge, off while the plug
// is in and switched on by Walls::OpenOutlet. Two-sided: the normal points from the closest wall
// point to the centre, whichever side the centre is on.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "silo/dem/wall_plane.hpp"

namespace silo::dem {

struct PlaneStripWall {
  Vec3 origin;              ///< p0: the start of the strip (s = 0), its y is irrelevant [m]
  Vec3 direction{1, 0, 0};  ///< u: unit vector in the x-z plane (u.y = 0) [-]
  double length = 1.0;      ///< extent along u [m] (> 0)
  bool start_edge = true;   ///< contacts with the edge at s = 0 (the outlet edge of a slot)
  bool end_edge = true;     ///< contacts with the edge at s = length
  std::uint16_t material = 0;

  /// Centre p [m]; near if the distance to the closest strip point is below cutoff [m].
  WallProximity Query(const Vec3& p, double cutoff) const {
    const double rx = p.x - origin.x, rz = p.z - origin.z;  // y plays no part
    const double s_raw = rx * direction.x + rz * direction.z;
    if ((s_raw < 0.0 && !start_edge) || (s_raw > length && !end_edge)) return {};
    const double s = std::clamp(s_raw, 0.0, length);
    const double dx = rx - s * direction.x, dz = rz - s * direction.z;
    const double dist = std::sqrt(dx * dx + dz * dz);
    if (dist >= cutoff || dist == 0.0) return {};
    const double inv = 1.0 / dist;
    return {true, Vec3{dx * inv, 0.0, dz * inv}, dist};
  }
  Vec3 End() const { return origin + length * direction; }  ///< the point s = length [m]
};

}  // namespace silo::dem
