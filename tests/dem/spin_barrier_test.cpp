// SpinBarrier (spin_barrier.hpp): no thread leaves a round before every thread has arrived, and
// what any thread wrote before the barrier is visible to all after it; on the spinning path, on
// the sleeping path (no spin), with more threads than cores (a waiting thread must sleep for the
// others to run), and over enough rounds to show a lost wake-up as a hang.
#include "silo/dem/spin_barrier.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>
#include <vector>

namespace silo::dem {
namespace {

// Each of `threads` threads writes its slot of round r, waits, then checks every slot of round
// r: a barrier that let a thread through early would show a stale slot.
void CheckRounds(int threads, int rounds, double spin_seconds) {
  SpinBarrier barrier;
  std::vector<int> slot(static_cast<std::size_t>(threads), -1);
  std::vector<int> stale(static_cast<std::size_t>(threads), 0);
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      for (int r = 0; r < rounds; ++r) {
        slot[static_cast<std::size_t>(t)] = r;
        barrier.Wait(threads, spin_seconds);
        for (int u = 0; u < threads; ++u)
          stale[static_cast<std::size_t>(t)] += slot[static_cast<std::size_t>(u)] != r;
        barrier.Wait(threads, spin_seconds);  // nobody writes round r + 1 before all have read
      }
    });
  for (auto& th : pool) th.join();
  for (int t = 0; t < threads; ++t) EXPECT_EQ(stale[static_cast<std::size_t>(t)], 0) << t;
}

TEST(SpinBarrier, SpinningThreadsMeetEveryRound) { CheckRounds(2, 2000, 1e-3); }

TEST(SpinBarrier, SleepingThreadsMeetEveryRound) { CheckRounds(2, 5000, 0.0); }

// 200,000 barrier rounds on the sleeping and the short-spin paths: a barrier on std::atomic::wait
// (GCC 12's libstdc++) hung after some 40,000 of them (a lost wake-up), which ctest's timeout
// turns into a failure.
TEST(SpinBarrier, NoWakeUpIsLostOverManyRounds) {
  CheckRounds(2, 100000, 0.0);
  CheckRounds(2, 100000, 5e-6);
}

TEST(SpinBarrier, MoreThreadsThanCoresStillMeet) { CheckRounds(6, 3000, 20e-6); }

// A lone thread is its round's last arrival: it must return at once, never spin or sleep. Ten
// rounds with a 1 s spin must take well under one spin: 0.5 s leaves room for a loaded CI machine
// descheduling the thread (tens of ms), while a barrier that spun before returning would take 10
// s. Then the same barrier must still serve two threads: a lone round that left its count
// unreset would let the first of two through alone (a stale slot) or hang.
TEST(SpinBarrier, OneThreadPassesAtOnce) {
  SpinBarrier barrier;
  const auto start = std::chrono::steady_clock::now();
  for (int r = 0; r < 10; ++r) barrier.Wait(1, 1.0);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(seconds, 0.5);
  std::vector<int> slot(2, -1);
  int stale = 0;
  std::thread other([&] {
    slot[1] = 1;
    barrier.Wait(2, 1e-3);
    stale += slot[0] != 1;
  });
  slot[0] = 1;
  barrier.Wait(2, 1e-3);
  const int mine = slot[1] != 1;
  other.join();
  EXPECT_EQ(stale + mine, 0);
}

}  // namespace
}  // namespace silo::dem
