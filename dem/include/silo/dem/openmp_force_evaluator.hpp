// The CPU force backend (force_evaluator.hpp): the batched pair kernel (pair_batch.hpp: Hertz +
// Tsuji, cohesion, Mindlin + Coulomb: the paper's Eqs. (4)-(5), contact_model.hpp) and the wall,
// drag and buoyancy forces on OpenMP threads. The owners of the half list are cut into one
// contiguous chunk per thread, balanced by list length at each build (Prepare). A chunk gathers
// the touching pairs of a run of its owners into its thread's PairBatch, evaluates them and adds
// the results owner by owner, in list order, with the walls and body forces of each owner, into
// its own buffer: F and T interleaved per particle, over only the indices its owners and their
// partners reach (its window: about n / threads plus a slab of neighbours). Reduce() sums the
// buffers in chunk order and zeroes them. For a given thread count every sum is formed from the
// same values in the same order: a run is bitwise reproducible, and bitwise the plain
// per-contact loop with one force array per thread summed in thread order.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "silo/dem/force_evaluator.hpp"
#include "silo/dem/pair_batch.hpp"
#include "silo/dem/spin_barrier.hpp"

namespace silo::dem {

class OpenMpForceEvaluator final : public ForceEvaluator {
 public:
  /// PrefetchPolicy::kAuto prefetches when the bytes the pair loop reads per step (WorkingSet)
  /// exceed this: 32 MiB, the last-level cache of one EPYC core complex (and more than most
  /// desktop L3s). Measured on this machine (docs/dem.md, "Fourth pass"; paired runs): 200,000
  /// particles (~80 MB) gain 7-14 %, 60,000 (~22 MB) are even, 20,000 (~7 MB) lose 8 % to the
  /// extra instructions.
  static constexpr std::size_t kPrefetchWorkingSetBytes = std::size_t{32} << 20;
  /// Bytes the pair loop touches per step: per particle the 11 columns it reads at a partner
  /// (x, y, z, radius, v, omega, mass) and its 6 force and torque sums; per list entry the
  /// partner index and the history.
  static std::size_t WorkingSet(std::size_t particles, std::size_t entries, int history_size) {
    return particles * 17 * 8 + entries * (4 + 8 * static_cast<std::size_t>(history_size));
  }

  void Configure(const ForceSettings& settings) override;
  int threads() const override { return settings_.threads; }
  int history_size() const override { return history_size_; }
  void Prepare(const ForceInputs& in) override;
  void Compute(int t, const ForceInputs& in) override;
  void Reduce(Particles& p, std::size_t begin, std::size_t end) override;
  ForceStatistics Statistics() const override;
  std::size_t MemoryBytes() const override;

 private:
  /// The chunk's owners (thread t's batch) into the chunk's buffer, which must be zero.
  template <class Model, class Drag, bool kPeriodic>
  void ForcesOnChunk(int chunk, int t, const ForceInputs& in);

  ForceSettings settings_;
  int history_size_ = 3;
  void (OpenMpForceEvaluator::*forces_on_chunk_)(int, int, const ForceInputs&) = nullptr;
  bool uniform_ = true;        // one material for every particle (set at each Prepare)
  bool monodisperse_ = false;  // one radius and one mass for every particle (each Prepare)
  bool prefetch_ = false;      // software prefetching on (PrefetchPolicy, decided at each Prepare)
  std::size_t lanes_ = 1;      // the batched kernel's vector width (PairBatchLanes)
  // Per chunk of owners: F and T interleaved (6 per particle) over its window of particles
  // [window_[c], + size / 6), the owner ranges (partition_, c + 1 bounds), and statistics.
  std::vector<ZeroPages> buffers_;
  std::vector<std::size_t> window_;
  // Per chunk, per block of kReduceBlock particles of its window: 1 if an owner or a partner of
  // the chunk lies in it. Reduce skips the others (their values are +0.0): where the particles
  // lie in strips (neighbor_list.hpp) a chunk's window spans the other strips too, for the few
  // partners across its strip's edge. Such a window's buffer is sparse (ZeroPages): only the
  // pages of its touched blocks become resident, so memory does not grow with threads x n.
  static constexpr std::size_t kReduceBlock = 64;
  std::vector<std::vector<std::uint8_t>> touched_;
  std::vector<std::size_t> partition_;
  struct alignas(64) ChunkSlot {       // a cache line each, [c] per chunk
    double max_ratio = 0.0;            // largest overlap / radius [-]
    std::uint32_t max_id = 0;          // its particle's id
    std::size_t pairs = 0, walls = 0;  // touching contacts
  };
  std::vector<ChunkSlot> slots_;
  // Per thread: the touching pairs of a run of owners, on cache lines of its own. A batch's
  // size is written four times per flush and its array pointers are read for every owner; side
  // by side (72 B each), thread 0's size and thread 1's pointers shared a line, which then moved
  // between the cores all the time: two threads ran the packing (20,000) at 1.13x one thread
  // instead of 1.76x on a Zen 5 VM, where a line moving between the two vCPUs is costly
  // (docs/dem.md, eleventh pass). The earlier Zen 3 VM hid most of it.
  struct alignas(64) ForceBatch {
    PairBatch pairs;
  };
  std::vector<ForceBatch> batches_;
  SpinBarrier barrier_;  // the end of Compute() on several threads
};

}  // namespace silo::dem
