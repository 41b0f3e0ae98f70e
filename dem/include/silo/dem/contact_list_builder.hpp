// Builds the contact lists of a DEM run (ContactState, contact_state.hpp) and carries the contact
// history from the old lists into the new ones. Two strategies, picked by
// SimulationOptions::backend:
//  - cell list + Verlet lists with a skin (ForceBackend::kVerletList; Verlet 1967, LAMMPS
//    `neighbor bin`, neighbor_list.hpp): a pair is listed when the surfaces are closer than the
//    skin, so the lists hold until some particle has moved more than skin/2; every
//    `sort_interval` builds the particles are re-ordered by cell for memory locality (in strips
//    where the grid's planes are wide; also at the first build then);
//  - the O(N^2) reference (ForceBackend::kBruteForce): every pair and wall tested, no skin, so
//    the lists are rebuilt every step; the fast path is tested against it.
// A build maps persistent id -> old index, removes particles on request (the sink), wraps
// positions into the periodic box, bins and lists, then transfers the history by key (contact
// history is keyed by the partner's id, so it survives sorting, wrapping and removals). The keys
// and the id map exist only during a build.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "silo/dem/contact_state.hpp"
#include "silo/dem/neighbor_list.hpp"
#include "silo/dem/particles.hpp"
#include "silo/dem/periodic.hpp"
#include "silo/dem/walls.hpp"

namespace silo::dem {

/// Whether a build re-orders the particles for memory locality (CellList::CellOrder).
enum class SortRequest {
  kNo,
  kYes,
  /// Only where the order cuts the grid's planes into strips (CellList::OrderUsesStrips): a run's
  /// first build. Where a plane fits CellList::kStripCells, an input order in layers (a lattice, a
  /// bed filled from below) already reads partners again within L2 and may be finer than cell
  /// order (the bench hopper's lattice rows: cell order cost it 2.4 %, docs/dem.md, twelfth
  /// pass); where a plane is wider, no order in layers does.
  kIfStrips,
};

class ContactListBuilder {
 public:
  /// brute_force: the O(N^2) reference without skin on one thread; else the cell list on
  /// `threads` OpenMP threads (the lists do not depend on the count).
  void Configure(bool brute_force, int threads, int history_size, const PeriodicBox& box);
  /// Throws InvalidParameters when a periodic box length is not above 2 x the list's cutoff
  /// (largest diameter 2 r_max + skin [m]; the minimum image must be unique) or holds fewer than
  /// three cells of the list.
  void CheckPeriodicBox(double r_max, double skin) const;
  /// New lists for the particles of `p` (compacted to keep[i] != 0 first, if given; sorted by
  /// cell as `sort` asks) against `walls`, with the history of `state`'s current lists; records the
  /// positions and the walls' revision. Returns true if it sorted.
  bool Build(Particles& p, const Walls& walls, double skin, SortRequest sort,
             const std::vector<std::uint8_t>* keep, ContactState& state);
  /// Key of every entry of a pair list: the partner's persistent id.
  static Column<std::uint32_t> PairKeys(const ContactList& list, const Column<std::uint32_t>& ids);
  std::size_t MemoryBytes() const { return cells_.MemoryBytes() + index_of_id_.capacity() * 4; }

 private:
  void WrapPositions(Particles& p) const;

  bool brute_force_ = false;
  int threads_ = 1;
  int history_size_ = 3;
  PeriodicBox box_;
  CellList cells_;
  std::vector<std::int32_t> index_of_id_;  // persistent id -> index in the old lists (a build)
};

}  // namespace silo::dem
