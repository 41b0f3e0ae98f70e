// The set of analytic walls of a scene: planes, discs/annuli, cone frusta (cylinders) and plane
// strips unbounded along y (slot hoppers), each with a material id from the MaterialTable and an
// active flag. Every wall contact is evaluated by the same ContactModel as particle pairs.
// OutletPlug is the removable plug of a hopper: a disc (cone) or a horizontal strip (slot) under
// the outlet that is active while filling; OpenOutlet() removes it and switches the outlet edges
// on (the cone's bottom rim, the inclined strips' start edges), so the outflow sees the sharp
// outlet edge.
#pragma once

#include <cstddef>
#include <string>
#include <variant>
#include <vector>

#include "silo/dem/wall_cone_frustum.hpp"
#include "silo/dem/wall_disc.hpp"
#include "silo/dem/wall_plane.hpp"
#include "silo/dem/wall_plane_strip.hpp"

namespace silo::dem {

using WallShape = std::variant<PlaneWall, DiscWall, ConeFrustumWall, PlaneStripWall>;

struct Wall {
  WallShape shape;
  bool active = true;
  std::string name;
  std::uint16_t material() const {
    return std::visit([](const auto& w) { return w.material; }, shape);
  }
  WallProximity Query(const Vec3& p, double cutoff) const {
    return std::visit([&](const auto& w) { return w.Query(p, cutoff); }, shape);
  }
  /// Throws silo::InvalidParameters if the geometry is degenerate (zero normal, radii, ...).
  void Validate() const;
};

struct OutletPlug {
  std::size_t plug_wall = 0;  ///< index of the plug: a DiscWall (cone) or PlaneStripWall (slot)
  /// Walls whose outlet edge opens: a ConeFrustumWall (its bottom rim) or the PlaneStripWalls of
  /// a slot (their start edge, s = 0).
  std::vector<std::size_t> outlet_walls;
};

class Walls {
 public:
  std::size_t Add(WallShape shape, std::string name = {}, bool active = true) {
    walls_.push_back({std::move(shape), active, std::move(name)});
    ++revision_;
    return walls_.size() - 1;
  }
  std::size_t size() const { return walls_.size(); }
  const Wall& operator[](std::size_t i) const { return walls_.at(i); }
  void SetActive(std::size_t i, bool active) {
    walls_.at(i).active = active;
    ++revision_;
  }
  /// Removes the plug: deactivates it and enables the outlet edge of each outlet wall (the cone's
  /// bottom rim, a strip's start edge). Throws InvalidParameters for another wall type.
  void OpenOutlet(const OutletPlug& plug);
  /// Active and edge flags of every wall (bit 0 active, bits 1-2 the edges: cone bottom/top,
  /// disc outer/inner, strip start/end), for checkpoints.
  std::vector<std::uint32_t> Flags() const;
  /// Restores Flags(); throws InvalidParameters if the count differs.
  void SetFlags(const std::vector<std::uint32_t>& flags);
  /// Changes whenever the set changes; the simulation rebuilds its wall lists then.
  std::size_t revision() const { return revision_; }
  void Validate() const;

 private:
  std::vector<Wall> walls_;
  std::size_t revision_ = 0;
};

}  // namespace silo::dem
