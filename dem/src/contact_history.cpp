#include "silo/dem/contact_history.hpp"

#include <omp.h>

#include <algorithm>

namespace silo::dem {

void TransferHistory(const ContactList& old_list, const std::vector<std::int32_t>& old_index_of_id,
                     const Column<std::uint32_t>& fresh_owner_id, ContactList& fresh, int threads) {
  const int hs = fresh.history_size;
  const std::size_t owners = fresh.owners();
  threads = std::max(1, threads);
  if (old_list.history_size != hs || hs == 0) {
    std::fill(fresh.history.begin(), fresh.history.end(), 0.0);
    return;
  }
  // Owners are independent (each writes only its own entries), so the owner ranges run in
  // parallel with the same result for any thread count; the explicit team size keeps a
  // one-thread run from spawning the default team.
#pragma omp parallel for num_threads(threads) schedule(static) if (threads > 1)
  for (std::size_t i = 0; i < owners; ++i) {
    std::fill(fresh.History(fresh.offset[i]), fresh.History(fresh.offset[i + 1]), 0.0);
    const std::uint32_t id = fresh_owner_id[i];
    if (id >= old_index_of_id.size()) continue;
    const std::int32_t oi = old_index_of_id[id];
    if (oi < 0 || static_cast<std::size_t>(oi) >= old_list.owners()) continue;
    for (std::uint32_t e = old_list.offset[oi]; e < old_list.offset[oi + 1]; ++e) {
      const double* h = old_list.History(e);
      bool nonzero = false;
      for (int k = 0; k < hs; ++k) nonzero = nonzero || h[k] != 0.0;
      if (!nonzero) continue;
      for (std::uint32_t f = fresh.offset[i]; f < fresh.offset[i + 1]; ++f) {
        if (fresh.key[f] == old_list.key[e]) {
          std::copy(h, h + hs, fresh.History(f));
          break;
        }
      }
    }
  }
}

}  // namespace silo::dem
