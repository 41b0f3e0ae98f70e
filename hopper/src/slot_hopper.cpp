#include "slot_hopper.hpp"

#include <algorithm>
#include <cmath>

namespace silo::hopper::slot {

double Volume(const HopperGeometry& g, double h) {
  const double hc = std::min(h, g.cone_height);
  // Trapezoid of the converging section: mean width b + hc tan(theta), times its height.
  double area = hc * (g.outlet_diameter + hc * std::tan(g.half_angle));
  if (h > g.cone_height) area += 2.0 * g.TopRadius() * (h - g.cone_height);
  return area * g.depth;
}

dem::PeriodicOptions PeriodicBox(const HopperGeometry& g) {
  dem::PeriodicOptions p;
  p.y = {true, -0.5 * g.depth, 0.5 * g.depth};
  return p;
}

dem::OutletPlug AddConvergingWallsAndPlug(dem::Walls& walls, const HopperGeometry& g, double r_max,
                                          std::uint16_t material) {
  dem::OutletPlug plug;
  const double s = std::sin(g.half_angle), c = std::cos(g.half_angle);
  for (const double side : {1.0, -1.0}) {
    dem::PlaneStripWall wall;
    wall.origin = {side * g.OutletRadius(), 0.0, 0.0};
    wall.direction = {side * s, 0.0, c};
    wall.length = g.cone_height / c;
    wall.start_edge = false;  // the plug closes the slot; OpenOutlet() switches the edge on
    wall.end_edge = false;    // meets the vertical wall (or is the open top)
    wall.material = material;
    plug.outlet_walls.push_back(walls.Add(wall, side > 0 ? "right wall" : "left wall"));
  }
  dem::PlaneStripWall bottom;
  bottom.origin = {-g.OutletRadius() - 2.0 * r_max, 0.0, 0.0};
  bottom.direction = {1.0, 0.0, 0.0};
  bottom.length = g.outlet_diameter + 4.0 * r_max;
  bottom.start_edge = bottom.end_edge = false;
  bottom.material = material;
  plug.plug_wall = walls.Add(bottom, "outlet plug");
  return plug;
}

void AddVerticalWalls(dem::Walls& walls, const HopperGeometry& g, double wall_top,
                      std::uint16_t material) {
  for (const double side : {1.0, -1.0}) {
    dem::PlaneStripWall wall;
    wall.origin = {side * g.TopRadius(), 0.0, g.cone_height};
    wall.direction = {0.0, 0.0, 1.0};
    wall.length = wall_top - g.cone_height;
    wall.start_edge = wall.end_edge = false;
    wall.material = material;
    walls.Add(wall, side > 0 ? "right vertical wall" : "left vertical wall");
  }
}

std::size_t Fill(dem::Particles& particles, const HopperGeometry& g, dem::InsertionOptions ins,
                 std::size_t count, double r_max, double* top, bool* stopped) {
  const double t = std::tan(g.half_angle);
  // A centre at height z clears the inclined wall if x <= half-width(z) - r / cos(theta).
  const double margin = r_max / std::cos(g.half_angle) + 0.05 * r_max;
  ins.periodic = PeriodicBox(g);
  std::size_t inserted = 0;
  auto insert = [&](double z0, double z1, double half_width) {
    if (*stopped || inserted >= count || z1 - z0 < 2.0 * r_max || half_width <= r_max) return;
    dem::InsertionRegion region;
    region.lo = {-half_width, -0.5 * g.depth, z0};
    region.hi = {half_width, 0.5 * g.depth, z1};
    ins.count = count - inserted;
    const dem::InsertionResult r = dem::InsertParticles(particles, region, ins);
    inserted += r.inserted;
    *stopped = r.stopped;
    ins.seed += 7919;  // the next region draws other numbers, reproducibly
  };
  const double layer = 4.0 * r_max;
  const double z_converging = std::min(*top, g.cone_height);
  // Bounded by the layer count too: z0 += layer never advances when a layer is below z's
  // resolution.
  const double layers = std::floor((z_converging - 3.0 * r_max) / layer) + 2.0;
  double k = 0;
  for (double z0 = r_max; z0 + 2.0 * r_max <= z_converging && k < layers && !*stopped;
       z0 += layer, ++k) {
    const double z1 = std::min(z0 + layer, z_converging);
    // The half-width at the lowest centre (z0 + r) bounds the layer; a box edge is r beyond a
    // centre.
    insert(z0, z1, g.OutletRadius() + (z0 + r_max) * t - margin + r_max);
  }
  const double vertical = g.TopRadius() - 0.05 * r_max;
  if (*top > g.cone_height) insert(g.cone_height, *top, vertical);
  // Random sequential insertion jams below its nominal density in narrow regions: add boxes of
  // the vertical section above until all particles are in (bounded).
  const double slab = 0.25 * std::max(g.cone_height, 10 * r_max);
  for (int slab_index = 0; slab_index < 80 && inserted < count; ++slab_index) {
    const double z0 = std::max(*top, g.cone_height);
    insert(z0, z0 + slab, vertical);
    *top = z0 + slab;
  }
  return inserted;
}

std::vector<std::vector<std::pair<double, double>>> WallProfiles(const HopperGeometry& g,
                                                                 double wall_top) {
  std::vector<std::pair<double, double>> right = {{g.OutletRadius(), 0.0},
                                                  {g.TopRadius(), g.cone_height}};
  if (wall_top > g.cone_height) right.emplace_back(g.TopRadius(), wall_top);
  std::vector<std::pair<double, double>> left;
  for (const auto& [x, z] : right) left.emplace_back(-x, z);
  return {left, right};
}

}  // namespace silo::hopper::slot
