// The contact state of a DEM run between two list builds: the Verlet half list of particle pairs
// and the per-particle wall list (contact_history.hpp: compressed rows with the tangential and
// rolling history of every entry), the positions at the last build, from which the time loop
// decides when the lists no longer cover every contact (a particle moved more than skin/2;
// Verlet 1967), and the walls' revision at the build (a wall switched on or off forces a build).
// ContactListBuilder (contact_list_builder.hpp) fills it, a ForceEvaluator reads the lists and
// writes their history, and a checkpoint stores all of it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "silo/dem/contact_history.hpp"

namespace silo::dem {

struct ContactState {
  ContactList pairs;               ///< owner = the smaller id; partner = a particle index
  ContactList walls;               ///< partner = a wall index
  Column<double> xb, yb, zb;       ///< positions at the last build [m]
  std::size_t walls_revision = 0;  ///< Walls::revision() at the last build

  /// Empty lists with `history_size` doubles per entry.
  void Reset(int history_size) {
    pairs = ContactList{};
    walls = ContactList{};
    pairs.history_size = walls.history_size = history_size;
  }
  /// Frees the lists' keys, which only a build uses (between builds they are the partners' ids
  /// and wall indices, restored from the partners at the next build).
  void ReleaseKeys() {
    Column<std::uint32_t>().swap(pairs.key);
    Column<std::uint32_t>().swap(walls.key);
  }
  std::size_t MemoryBytes() const {
    return pairs.MemoryBytes() + walls.MemoryBytes() +
           (xb.capacity() + yb.capacity() + zb.capacity()) * 8;
  }
};

}  // namespace silo::dem
