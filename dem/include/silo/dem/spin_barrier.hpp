// The barriers inside a DEM step (Simulation::Step after the drift and before the parallel
// region's end, OpenMpForceEvaluator::Compute after the forces): a thread that arrives first
// spins for up to `spin_seconds`, then sleeps on the barrier's word (a futex on Linux) until the
// last one arrives.
//
// Why not `#pragma omp barrier`: under OMP_WAIT_POLICY=passive (the policy for shared machines,
// docs/dem.md) libgomp's barrier puts the first thread to sleep at once, and waking it costs about
// 15 us on the development VM (a fork, two barriers and a join took 68 us per step with empty
// work, against 1.6 us spinning; thirteenth pass), and a step of 20,000 particles on two threads
// takes ~0.75 ms. With the libgomp default policy the barrier spins for
// up to ~300,000 rounds instead, and under a competing process that spinning thread takes the core
// the thread adapter's one-thread probe needs (ninth pass). A bounded spin keeps both: on a quiet
// machine the two threads of a step arrive within a few microseconds of each other and neither
// sleeps; with a competitor, a thread whose partner is descheduled gives the core up after
// spin_seconds. Measured (bench, two threads, passive policy for the region's fork and join,
// alternating runs against libgomp's barriers): packing 20,000 1.073x, hopper 20,000 1.114x,
// packing 200,000 about 1.02x; with `yes` on one core unchanged (the adapter runs one thread).
//
// Sense by generation: the last thread to arrive resets the count and then advances the
// generation, which the waiting threads read, so everything written before the barrier by any
// thread is visible after it to all. A thread about to sleep counts itself in `sleepers_` first;
// the last arrival issues the futex wake only when someone sleeps (a wake costs a system call).
#pragma once

#include <atomic>
#include <chrono>
#include <climits>
#include <thread>
#if defined(__linux__)
#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

namespace silo::dem {

/// The spin of a step's barriers [s]: the default (SimulationOptions::barrier_spin, measured in
/// the thirteenth pass) and the largest accepted (longer only burns a core a competitor needs).
inline constexpr double kDefaultBarrierSpin = 50e-6;
inline constexpr double kMaxBarrierSpin = 0.01;

class SpinBarrier {
  static_assert(sizeof(std::atomic<unsigned>) == sizeof(unsigned) &&
                    std::atomic<unsigned>::is_always_lock_free,
                "the futex sleeps on the generation's own word");

 public:
  SpinBarrier() = default;
  // A copy (or move) is a new barrier: between rounds a barrier holds nothing to carry over, and
  // its owners (Simulation, OpenMpForceEvaluator) are moved only outside a step.
  SpinBarrier(const SpinBarrier&) {}
  SpinBarrier& operator=(const SpinBarrier&) { return *this; }
  /// Returns when `threads` threads (this one included) have called Wait for this round.
  /// `spin_seconds` [s]: how long a waiting thread spins before it sleeps (0: sleeps at once).
  void Wait(int threads, double spin_seconds) {
    const unsigned round = generation_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) + 1 == threads) {
      arrived_.store(0, std::memory_order_relaxed);
      // seq_cst with the sleepers' count below: either this thread sees a sleeper and wakes it,
      // or the sleeper sees the new generation and does not sleep (no lost wake-up).
      generation_.store(round + 1, std::memory_order_seq_cst);
      if (sleepers_.load(std::memory_order_seq_cst) > 0) WakeAll();
      return;
    }
    using Clock = std::chrono::steady_clock;
    const Clock::time_point start = Clock::now();
    // The clock is read every 32 pauses (a pause is some 10-70 cycles): the spin's length is
    // then exact to well under a microsecond, and the clock reads cost nothing noticeable.
    for (unsigned k = 1; generation_.load(std::memory_order_acquire) == round; ++k) {
      Pause();
      if (k % 32 == 0 &&
          std::chrono::duration<double>(Clock::now() - start).count() >= spin_seconds)
        break;
    }
    if (generation_.load(std::memory_order_acquire) != round) return;
    sleepers_.fetch_add(1, std::memory_order_seq_cst);
    while (generation_.load(std::memory_order_seq_cst) == round) Sleep(round);
    sleepers_.fetch_sub(1, std::memory_order_relaxed);
  }

 private:
  static void Pause() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  }
  // Sleeps until the generation may have changed from `round` (returns at once if it has). Not
  // std::atomic::wait with a release store and notify_all: with GCC 12's libstdc++ that hung
  // after some 40,000 rounds (first in a real hopper run: one thread asleep in the barrier after
  // the forces while the other had passed it). notify_all skips its system call when it sees no
  // waiter in libstdc++'s count, and a release store of the new value is not ordered before that
  // read, so a thread could go to sleep on the old value unseen. Here the store and the count
  // are both seq_cst (see Wait).
  void Sleep(unsigned round) {
#if defined(__linux__)
    syscall(SYS_futex, reinterpret_cast<unsigned*>(&generation_), FUTEX_WAIT_PRIVATE, round,
            nullptr, nullptr, 0);
#else
    (void)round;
    std::this_thread::yield();
#endif
  }
  void WakeAll() {
#if defined(__linux__)
    syscall(SYS_futex, reinterpret_cast<unsigned*>(&generation_), FUTEX_WAKE_PRIVATE, INT_MAX,
            nullptr, nullptr, 0);
#endif
  }
  // On lines of their own: the count is written by every arriving thread, the generation read
  // by every waiting one.
  alignas(64) std::atomic<int> arrived_{0};
  alignas(64) std::atomic<unsigned> generation_{0};
  std::atomic<int> sleepers_{0};  // threads in Sleep() or about to be (beside the generation)
};

}  // namespace silo::dem
