#include "silo/dem/walls.hpp"

#include <cmath>

#include "silo/core/error.hpp"

namespace silo::dem {

namespace {
void Require(bool ok, const std::string& wall, const std::string& what) {
  if (!ok) throw InvalidParameters("wall '" + wall + "': " + what);
}
}  // namespace

void Wall::Validate() const {
  std::visit(
      [&](const auto& w) {
        using T = std::decay_t<decltype(w)>;
        if constexpr (std::is_same_v<T, PlaneWall>) {
          Require(std::abs(Norm(w.normal) - 1.0) < 1e-9, name, "normal must be a unit vector");
        } else if constexpr (std::is_same_v<T, DiscWall>) {
          Require(std::abs(Norm(w.normal) - 1.0) < 1e-9, name, "normal must be a unit vector");
          Require(w.inner_radius >= 0.0 && w.outer_radius > w.inner_radius, name,
                  "need 0 <= inner_radius < outer_radius [m]");
        } else if constexpr (std::is_same_v<T, ConeFrustumWall>) {
          Require(w.z_top > w.z_bottom, name, "need z_top > z_bottom [m]");
          Require(w.r_bottom >= 0.0 && w.r_top >= 0.0, name, "radii must be >= 0 [m]");
        } else {
          Require(std::abs(Norm(w.direction) - 1.0) < 1e-9 && w.direction.y == 0.0, name,
                  "direction must be a unit vector in the x-z plane (y component 0)");
          Require(w.length > 0.0 && std::isfinite(w.length), name, "length must be > 0 [m]");
        }
      },
      shape);
}

void Walls::OpenOutlet(const OutletPlug& plug) {
  SetActive(plug.plug_wall, false);
  for (std::size_t i : plug.outlet_walls) {
    WallShape& shape = walls_.at(i).shape;
    if (auto* cone = std::get_if<ConeFrustumWall>(&shape)) {
      cone->bottom_edge = true;
    } else if (auto* strip = std::get_if<PlaneStripWall>(&shape)) {
      strip->start_edge = true;
    } else {
      throw InvalidParameters("OpenOutlet: wall " + std::to_string(i) +
                              " is neither a ConeFrustumWall nor a PlaneStripWall");
    }
  }
  ++revision_;
}

std::vector<std::uint32_t> Walls::Flags() const {
  std::vector<std::uint32_t> flags;
  for (const Wall& w : walls_) {
    std::uint32_t f = w.active ? 1u : 0u;
    if (const auto* c = std::get_if<ConeFrustumWall>(&w.shape))
      f |= (c->bottom_edge ? 2u : 0u) | (c->top_edge ? 4u : 0u);
    if (const auto* d = std::get_if<DiscWall>(&w.shape))
      f |= (d->outer_edge ? 2u : 0u) | (d->inner_edge ? 4u : 0u);
    if (const auto* s = std::get_if<PlaneStripWall>(&w.shape))
      f |= (s->start_edge ? 2u : 0u) | (s->end_edge ? 4u : 0u);
    flags.push_back(f);
  }
  return flags;
}

void Walls::SetFlags(const std::vector<std::uint32_t>& flags) {
  if (flags.size() != walls_.size())
    throw InvalidParameters("wall flags: " + std::to_string(flags.size()) + " given for " +
                            std::to_string(walls_.size()) + " walls");
  for (std::size_t i = 0; i < walls_.size(); ++i) {
    Wall& w = walls_[i];
    w.active = (flags[i] & 1u) != 0;
    if (auto* c = std::get_if<ConeFrustumWall>(&w.shape)) {
      c->bottom_edge = (flags[i] & 2u) != 0;
      c->top_edge = (flags[i] & 4u) != 0;
    }
    if (auto* d = std::get_if<DiscWall>(&w.shape)) {
      d->outer_edge = (flags[i] & 2u) != 0;
      d->inner_edge = (flags[i] & 4u) != 0;
    }
    if (auto* s = std::get_if<PlaneStripWall>(&w.shape)) {
      s->start_edge = (flags[i] & 2u) != 0;
      s->end_edge = (flags[i] & 4u) != 0;
    }
  }
  ++revision_;
}

void Walls::Validate() const {
  for (const auto& w : walls_) w.Validate();
}

}  // namespace silo::dem
