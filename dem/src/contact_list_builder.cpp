#include "silo/dem/contact_list_builder.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "silo/core/error.hpp"

namespace silo::dem {

void ContactListBuilder::Configure(bool brute_force, int threads, int history_size,
                                   const PeriodicBox& box) {
  brute_force_ = brute_force;
  threads_ = threads;
  history_size_ = history_size;
  box_ = box;
}

void ContactListBuilder::CheckPeriodicBox(double r_max, double skin) const {
  static const char* const kAxis[3] = {"x", "y", "z"};
  const double reach = 2.0 * r_max + skin;  // largest diameter + skin: the list's cutoff
  for (int d = 0; d < 3; ++d) {
    if (!box_.Periodic(d)) continue;
    const double length = box_.length[d];
    if (!(length > 2.0 * reach))
      throw InvalidParameters(
          fmt::format("periodic.{0}: box length {1:.6g} m (hi - lo) must exceed 2 x (largest "
                      "diameter {2:.6g} m "
                      "+ skin {3:.6g} m) = {4:.6g} m, so that the minimum image is unique",
                      kAxis[d], length, 2.0 * r_max, skin, 2.0 * reach));
    if (length < 3.0 * reach)
      throw InvalidParameters(fmt::format(
          "periodic.{0}: box length {1:.6g} m (hi - lo) must hold at least 3 cells of the "
          "neighbour list, i.e. be >= 3 x (largest diameter {2:.6g} m + skin {3:.6g} m) = {4:.6g} "
          "m",
          kAxis[d], length, 2.0 * r_max, skin, 3.0 * reach));
  }
}

void ContactListBuilder::WrapPositions(Particles& p) const {
  Column<double>* c[3] = {&p.x, &p.y, &p.z};
  for (int d = 0; d < 3; ++d)
    if (box_.Periodic(d))
      for (double& v : *c[d]) v = box_.Wrap(v, d);
}

Column<std::uint32_t> ContactListBuilder::PairKeys(const ContactList& list,
                                                   const Column<std::uint32_t>& ids) {
  Column<std::uint32_t> keys(list.entries());
  for (std::size_t e = 0; e < keys.size(); ++e) keys[e] = ids[list.partner[e]];
  return keys;
}

bool ContactListBuilder::Build(Particles& p, const Walls& walls, double skin, SortRequest sort,
                               const std::vector<std::uint8_t>* keep, ContactState& state) {
  // Map persistent id -> index in the current (old) lists, then remove and re-sort.
  index_of_id_.assign(p.next_id, -1);
  for (std::size_t i = 0; i < state.pairs.owners() && i < p.size(); ++i)
    index_of_id_[p.id[i]] = static_cast<std::int32_t>(i);
  // Keys exist only during a build (TransferHistory matches by them): between builds they are
  // the partners' ids and wall indices, restored here from the indices before these change.
  state.pairs.key = PairKeys(state.pairs, p.id);
  state.walls.key = state.walls.partner;
  if (keep != nullptr) p.Compact(*keep);
  p.ShrinkToFit();  // spare capacity of Add() and Compact(): up to half the particle memory
  // Into the periodic box before binning; the lists keep their keys, so history is untouched.
  if (box_.Any()) WrapPositions(p);
  ContactList old_pairs = std::move(state.pairs);
  ContactList old_walls = std::move(state.walls);
  state.Reset(history_size_);

  bool sorted = false;
  double r_max = 0.0;
  for (double r : p.radius) r_max = std::max(r_max, r);
  if (brute_force_) {
    BuildPairListBruteForce(p, 0.0, state.pairs, box_);
    BuildWallList(p, walls, 0.0, state.walls);
  } else {
    cells_.Build(p, 2.0 * r_max + skin, box_);
    const bool reorder =
        sort == SortRequest::kYes || (sort == SortRequest::kIfStrips && cells_.OrderUsesStrips());
    if (reorder && p.size() > 1) {
      p.Permute(cells_.CellOrder());
      cells_.Build(p, 2.0 * r_max + skin, box_);
      sorted = true;
    }
    cells_.BuildPairList(p, skin, threads_, state.pairs);
    BuildWallList(p, walls, skin, state.walls, threads_);
  }
  const int nt = brute_force_ ? 1 : threads_;
  if (old_pairs.owners() > 0) TransferHistory(old_pairs, index_of_id_, p.id, state.pairs, nt);
  if (old_walls.owners() > 0) TransferHistory(old_walls, index_of_id_, p.id, state.walls, nt);
  state.ReleaseKeys();
  std::vector<std::int32_t>().swap(index_of_id_);
  state.xb = p.x;
  state.yb = p.y;
  state.zb = p.z;
  state.walls_revision = walls.revision();
  return sorted;
}

}  // namespace silo::dem
