// Contact lists with history in compressed-row form. Owner i's entries are
// [offset[i], offset[i+1]); each entry names its partner (a particle index or a wall index), the
// partner's persistent key (particle id or wall index) and kHistorySize doubles of history
// (tangential shear [m], rolling torque [N m]). Keys, not indices, identify a contact, so
// TransferHistory() carries every open contact's history from an old list to a freshly built one
// even when the particles were re-sorted or others removed in between.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "silo/dem/huge_page_allocator.hpp"

namespace silo::dem {

struct ContactList {
  int history_size = 3;
  Column<std::uint32_t> offset{0};  ///< owners + 1
  Column<std::uint32_t> partner;    ///< per entry
  Column<std::uint32_t> key;        ///< per entry: partner id (or wall index)
  Column<double> history;           ///< per entry, history_size each

  std::size_t owners() const { return offset.size() - 1; }
  std::size_t entries() const { return partner.size(); }
  double* History(std::size_t entry) { return history.data() + entry * history_size; }
  const double* History(std::size_t entry) const { return history.data() + entry * history_size; }
  std::size_t MemoryBytes() const {
    return offset.capacity() * 4 + partner.capacity() * 4 + key.capacity() * 4 +
           history.capacity() * 8;
  }
};

/// Copies the non-zero histories of `old_list` into `fresh`, matching owner by persistent id and
/// entry by key. old_index_of_id[id] is the owner's index in old_list (or -1); fresh_owner_id[i]
/// is the id of fresh owner i. Contacts absent from `fresh` are dropped (they are open). Owners are
/// processed on `threads` OpenMP threads; the result does not depend on the count.
void TransferHistory(const ContactList& old_list, const std::vector<std::int32_t>& old_index_of_id,
                     const Column<std::uint32_t>& fresh_owner_id, ContactList& fresh,
                     int threads = 1);

}  // namespace silo::dem
