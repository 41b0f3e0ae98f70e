// Measurements at the hopper outlet, as the paper reports them (Figs. 4, 7, 8):
//  - the mean axial velocity of the particles in the outlet zone, positive for outflow (the
//    paper's "averaged particle velocity at the outflow"): a disc of the outlet diameter and a set
//    height (1-2 particle diameters) just above the outlet plane;
//  - the solid fraction of that zone (sphere volume inside the zone slab, by exact spherical-cap
//    volumes in z; radially by centre), for the outlet porosity;
//  - the mass flow through the outlet plane, each particle counted once, when its centre first
//    crosses the plane downwards inside the outlet radius;
//  - the radial profile of the axial outlet velocity (Fig. 7), accumulated over time in annuli.
// A slot outlet (OutletShape::kSlot, plane flow with periodic depth along y) is the slab
// |x| < b/2, all y: the zone is b x height x depth, the counter counts centres crossing inside
// |x| <= b/2, and the profile is across the slot (SampleSlotProfile).
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <unordered_set>
#include <vector>

#include "silo/analysis/particle_view.hpp"

namespace silo::analysis {

enum class OutletShape : std::uint8_t { kDisc, kSlot };

struct OutletZone {
  double outlet_z = 0.0;        ///< height of the outlet plane [m]
  double outlet_radius = 0.01;  ///< b/2 [m]: the disc's radius, or half the slot width
  double height = 1e-3;         ///< zone height above the plane, 1-2 particle diameters [m]
  OutletShape shape = OutletShape::kDisc;
  double depth = 0.0;  ///< slot only: periodic extent along y [m] (> 0)

  bool IsValid(std::string* error) const;
  /// Whether a centre at (x, y) is over the outlet: inside the disc, or |x| <= b/2 for a slot.
  bool Over(double x, double y) const {
    return shape == OutletShape::kSlot ? std::abs(x) <= outlet_radius
                                       : x * x + y * y <= outlet_radius * outlet_radius;
  }
  double Volume() const;  ///< pi (b/2)^2 height, or b height depth for a slot [m^3]
};

struct OutletSample {
  double v_outlet = 0.0;        ///< mean -v_z of the particles whose centres are in the zone [m/s]
  double solid_fraction = 0.0;  ///< solids volume in the zone / zone volume [-]
  std::size_t particles_in_zone = 0;
};

/// Instantaneous outlet-zone measurement.
OutletSample MeasureOutletZone(const ParticleView& particles, const OutletZone& zone);

/// Volume of a sphere (centre height zc, radius R) between the planes z0 < z1 [m^3].
double SphereVolumeBetweenPlanes(double zc, double radius, double z0, double z1);

/// Counts the mass that crosses the outlet plane downwards, each particle once.
class OutletCrossingCounter {
 public:
  explicit OutletCrossingCounter(OutletZone zone) : zone_(zone) {}
  /// Call once per measured step, with the particles still in the domain. Returns the mass that
  /// crossed since the previous call [kg]. A particle is counted the first time its centre is
  /// below the plane while it was above at the previous call, within the outlet radius.
  double Update(const ParticleView& particles);
  double total_mass() const { return total_mass_; }  ///< [kg]
  std::size_t total_count() const { return crossed_.size(); }
  /// Restores the state saved by CrossedIds(), AboveIds() and total_mass() (checkpoints).
  void Restore(const std::vector<std::uint32_t>& crossed_ids,
               const std::vector<std::uint32_t>& above_ids, double total_mass);
  std::vector<std::uint32_t> CrossedIds() const;  ///< sorted
  std::vector<std::uint32_t> AboveIds() const;    ///< sorted

 private:
  OutletZone zone_;
  std::unordered_set<std::uint32_t> above_;    // ids last seen above the plane
  std::unordered_set<std::uint32_t> crossed_;  // ids already counted
  double total_mass_ = 0.0;
};

/// One sample of the radial profile: per annulus of equal width from r = 0 to the outlet radius,
/// the sum of -v_z and the number of the zone's particles in it.
struct RadialSample {
  std::vector<double> sum;    ///< [m/s] summed over the annulus' particles
  std::vector<double> count;  ///< particles
};
RadialSample SampleRadialProfile(const ParticleView& particles, const OutletZone& zone, int bins);
/// One sample of the profile across a slot: `bins` strips of equal width from x = -b/2 to b/2
/// (all y), the sum of -v_z and the number of the zone's particles in each.
RadialSample SampleSlotProfile(const ParticleView& particles, const OutletZone& zone, int bins);

/// Time-averaged radial profile of the axial outlet velocity (paper Fig. 7): annuli of equal
/// width from r = 0 to the outlet radius; each sample adds the -v_z of zone particles to its
/// annulus.
class RadialProfile {
 public:
  RadialProfile(OutletZone zone, int bins);
  void Add(const ParticleView& particles);
  int bins() const { return static_cast<int>(sum_.size()); }
  double BinCentre(int k) const;     ///< [m]
  double MeanVelocity(int k) const;  ///< [m/s]; 0 for an empty bin
  std::size_t Count(int k) const { return count_[k]; }

 private:
  OutletZone zone_;
  std::vector<double> sum_;
  std::vector<std::size_t> count_;
};

}  // namespace silo::analysis
