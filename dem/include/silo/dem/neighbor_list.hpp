// Neighbour search: a cell list binning the spheres, from which Verlet lists with a skin are built
// (Verlet 1967; LAMMPS `neighbor bin`). A pair is listed once, under the partner with the smaller
// persistent id ("half list" keyed by id, so the owner of a contact never changes when particles
// are re-sorted), if their surfaces are closer than the skin. Walls get a per-particle list of the
// walls closer than the skin. The lists are valid until some particle has moved more than skin/2
// since the build (NeedsRebuild). CellOrder() gives the permutation that sorts particles by cell,
// used periodically for memory locality. BuildPairListBruteForce is the O(N^2) reference.
// Periodic axes (periodic.hpp): the cell grid spans the periodic box exactly along them, the
// neighbour cells wrap, and distances are minimum images; particles must lie within skin/2 of
// the box (the simulation wraps them into it before each build).
#pragma once

#include <cstdint>
#include <vector>

#include "silo/dem/contact_history.hpp"
#include "silo/dem/particles.hpp"
#include "silo/dem/periodic.hpp"
#include "silo/dem/walls.hpp"

namespace silo::dem {

class CellList {
 public:
  /// Bins all particles into cells of at least `cell_size` [m] over their bounding box, and along
  /// a periodic axis of `box` over the periodic box (cells of L / floor(L / cell_size)).
  void Build(const Particles& p, double cell_size, const PeriodicBox& box = PeriodicBox{});
  /// Cells per plane of the grid (x-y, at one z) above which CellOrder() cuts the planes into
  /// strips. In cell order a particle is read as the partner of an owner one plane below, and
  /// again as an owner one plane of particles later; the pair loop streams about 400 B per
  /// particle between the two (its own columns, list and history), so a plane of 768 cells
  /// (about 2,000 particles in a dense packing) is the most whose partners are still in a 1 MB
  /// L2 when read again. A fixed number, not the host's cache: the order, and so the bits of a
  /// run, must not depend on the machine.
  static constexpr int kStripCells = 768;
  /// Permutation (new index -> old index) for memory locality: particles by cell, x fastest,
  /// then y, then z. Where a plane holds more than kStripCells cells, it is cut into strips of
  /// whole y rows (as few strips of equal rows as keep each within kStripCells cells, or one
  /// row where a row alone holds more), and the order
  /// runs through one strip's cells, x fastest, then y within the strip, then z, before the
  /// next strip: the reuse distance is then one strip's plane, not the grid's.
  std::vector<std::uint32_t> CellOrder() const;
  /// True if CellOrder() cuts the planes into strips (the grid's plane exceeds kStripCells).
  bool OrderUsesStrips() const {
    return static_cast<std::size_t>(dims_[0]) * dims_[1] > kStripCells;
  }
  /// Pair list (half, by id) of surfaces closer than skin [m]; threads: OpenMP threads.
  void BuildPairList(const Particles& p, double skin, int threads, ContactList& out) const;
  std::size_t MemoryBytes() const { return (cell_start_.capacity() + sorted_.capacity()) * 4; }

 private:
  template <bool kPeriodic>
  void BuildPairListImpl(const Particles& p, double skin, int threads, ContactList& out) const;
  // Neighbour cells of cell c along axis d (ascending on a bounded axis); returns their count.
  int NeighbourCells(int c, int d, int* out) const;

  PeriodicBox box_;
  double lo_[3] = {0, 0, 0};
  double inv_cell_[3] = {1.0, 1.0, 1.0};
  int dims_[3] = {1, 1, 1};
  std::vector<std::uint32_t> cell_start_;  // cells + 1
  std::vector<std::uint32_t> sorted_;      // particle indices by cell
  std::vector<std::uint32_t> cell_of_;     // per particle
};

/// O(N^2) reference: the same pairs as CellList::BuildPairList (in a canonical order), with
/// minimum-image distances along the periodic axes of `box`.
void BuildPairListBruteForce(const Particles& p, double skin, ContactList& out,
                             const PeriodicBox& box = PeriodicBox{});

/// Per particle, the active walls whose surface is closer than skin [m]; `threads` OpenMP threads
/// (the list does not depend on the count).
void BuildWallList(const Particles& p, const Walls& walls, double skin, ContactList& out,
                   int threads = 1);

/// Sorts each owner's entries by key, so that lists built by different paths compare equal.
void SortEntriesByKey(ContactList& list);

}  // namespace silo::dem
