// ThreadAdapter (thread_adapter.hpp) on scripted step times: it keeps the backend's count while
// that is faster, also across a short stall, moves to one thread when one thread is no slower and
// back when all threads are clearly faster again, does not flip back and forth on a tie, ends
// clearly decided probes early, ignores list-rebuild steps, and stays put when disabled.
#include "silo/dem/thread_adapter.hpp"

#include <gtest/gtest.h>

#include <functional>

namespace silo::dem {
namespace {

// Runs `steps` steps, each taking seconds_for(threads of that step).
void RunSteps(ThreadAdapter& a, int steps, const std::function<double(int)>& seconds_for) {
  for (int s = 0; s < steps; ++s) {
    const int t = a.Next();
    a.Record(seconds_for(t), false);
  }
}

TEST(ThreadAdapter, KeepsAllThreadsWhileTheyAreFaster) {
  ThreadAdapter a;
  a.Reset(2, true);
  EXPECT_EQ(a.Next(), 2);
  int one_thread_steps = 0;
  for (int s = 0; s < 20000; ++s) {
    const int t = a.Next();
    one_thread_steps += t == 1;
    a.Record(t == 2 ? 1.0e-3 : 1.6e-3, false);
  }
  EXPECT_EQ(a.switches(), 0);
  EXPECT_EQ(a.current(), 2);
  // Probing costs: the first probe at step 40, then stretches doubling from 100 to 12,800 steps,
  // probes at steps 40, 145, 350, 755, 1560, 3165, 6370 and 12775; one thread is 1.6x slower, so
  // each ends after kMinProbe steps.
  EXPECT_EQ(one_thread_steps, 8 * ThreadAdapter::kMinProbe);
  EXPECT_EQ(a.one_thread_steps(), one_thread_steps);
}

TEST(ThreadAdapter, LongStepsAreProbedForAboutFiftyMilliseconds) {
  // 40 ms steps: a probe of 20 steps would take 0.8 s on the slower count; it takes
  // kMinProbe = 5 (0.2 s), the most that kProbeSeconds allows above that floor. One thread is
  // 1.1x slower here, within kDecided, so every probe runs its full length.
  ThreadAdapter a;
  a.Reset(2, true);
  RunSteps(a, 1000, [](int t) { return t == 2 ? 40e-3 : 44e-3; });
  EXPECT_EQ(a.switches(), 0);
  EXPECT_EQ(a.one_thread_steps(), 4 * ThreadAdapter::kMinProbe);  // probes at 40, 145, 350, 755
  // 20 ms steps: 3 steps make 50 ms, so the floor of 5 holds; 5 ms steps: 10 steps.
  for (auto [step, length] : {std::pair{20e-3, 5}, std::pair{5e-3, 10}, std::pair{1e-3, 20}}) {
    ThreadAdapter b;
    b.Reset(2, true);
    RunSteps(b, ThreadAdapter::kFirstProbe + ThreadAdapter::kProbe,
             [step = step](int t) { return t == 2 ? step : 1.1 * step; });
    EXPECT_EQ(b.one_thread_steps(), length) << "step " << step << " s";
  }
}

TEST(ThreadAdapter, AClearlyLosingProbeEndsEarly) {
  // Under a competitor two threads take 1.6x the time of one: the first probe, of one thread,
  // wins after kMinProbe steps, and on one thread every probe of two threads ends after kMinProbe
  // steps instead of 20. Then the competitor leaves.
  ThreadAdapter a;
  a.Reset(2, true);
  RunSteps(a, 5000, [](int t) { return t == 2 ? 1.6e-3 : 1.0e-3; });
  EXPECT_EQ(a.current(), 1);
  EXPECT_EQ(a.switches(), 1);
  // On two threads: the first 40 steps, then probes at steps 145, 350, 755, 1560 and 3165.
  EXPECT_EQ(5000 - a.one_thread_steps(), ThreadAdapter::kFirstProbe + 5 * ThreadAdapter::kMinProbe);
  RunSteps(a, 2000, [](int t) { return t == 2 ? 0.6e-3 : 1.0e-3; });  // the probe at step 6370
  EXPECT_EQ(a.current(), 2);
}

TEST(ThreadAdapter, AShortStallBeforeAProbeDoesNotSwitch) {
  // A quiet machine whose host stalls a vCPU in the 5 steps before the first probe (3.5x slower
  // steps). Over the last 20 steps two threads would look slower than one (1.625 against 1.6 ms
  // per step); over the reference of the stretch (40 steps here) they are not (1.31 ms).
  ThreadAdapter a;
  a.Reset(2, true);
  for (int s = 0; s < 1000; ++s) {
    const int t = a.Next();
    const bool stall = s >= ThreadAdapter::kFirstProbe - 5 && s < ThreadAdapter::kFirstProbe;
    a.Record(t == 1 ? 1.6e-3 : (stall ? 3.5e-3 : 1.0e-3), false);
  }
  EXPECT_EQ(a.switches(), 0);
  EXPECT_EQ(a.current(), 2);
}

TEST(ThreadAdapter, TheFirstProbeComesEarly) {
  // A competitor that is there from the start: one thread takes over after the first probe.
  ThreadAdapter a;
  a.Reset(2, true);
  RunSteps(a, ThreadAdapter::kFirstProbe + ThreadAdapter::kProbe,
           [](int t) { return t == 2 ? 1.1e-3 : 1.0e-3; });
  EXPECT_EQ(a.current(), 1);
  EXPECT_EQ(a.switches(), 1);
}

TEST(ThreadAdapter, MovesToOneThreadUnderACompetitorAndBack) {
  ThreadAdapter a;
  a.Reset(2, true);
  RunSteps(a, 1000, [](int t) { return t == 2 ? 1.3e-3 : 1.0e-3; });  // a competitor holds a core
  EXPECT_EQ(a.current(), 1);
  EXPECT_EQ(a.switches(), 1);
  RunSteps(a, 1000, [](int t) { return t == 2 ? 0.6e-3 : 1.0e-3; });  // it has gone
  EXPECT_EQ(a.current(), 2);
  EXPECT_EQ(a.switches(), 2);
}

TEST(ThreadAdapter, ATieGoesToOneThreadAndStaysThere) {
  // Equal step times: one thread wins (it leaves a core free), and all threads, not 10 % faster,
  // do not win it back, however often they are probed.
  ThreadAdapter a;
  a.Reset(2, true);
  RunSteps(a, 20000, [](int) { return 1.0e-3; });
  EXPECT_EQ(a.current(), 1);
  EXPECT_EQ(a.switches(), 1);
  ThreadAdapter b;
  b.Reset(2, true);
  RunSteps(b, 1000, [](int) { return 1.0e-3; });
  RunSteps(b, 20000, [](int t) { return t == 2 ? 0.95e-3 : 1.0e-3; });  // 5 %: within the 10 %
  EXPECT_EQ(b.current(), 1);
  EXPECT_EQ(b.switches(), 1);
}

TEST(ThreadAdapter, OneThreadSlightlySlowerKeepsAllThreads) {
  ThreadAdapter a;
  a.Reset(2, true);
  RunSteps(a, 20000, [](int t) { return t == 2 ? 1.0e-3 : 1.03e-3; });
  EXPECT_EQ(a.switches(), 0);
  EXPECT_EQ(a.current(), 2);
}

TEST(ThreadAdapter, RebuildStepsAreNotTimed) {
  ThreadAdapter a;
  a.Reset(2, true);
  for (int s = 0; s < 5000; ++s) {
    const int t = a.Next();
    // Every 10th step rebuilds and takes long; it must not count against either count.
    const bool rebuilt = s % 10 == 0;
    a.Record(rebuilt ? 50e-3 : (t == 2 ? 1.0e-3 : 1.5e-3), rebuilt);
  }
  EXPECT_EQ(a.switches(), 0);
  EXPECT_EQ(a.current(), 2);
}

TEST(ThreadAdapter, DisabledOrOneThreadNeverChanges) {
  for (auto [threads, enabled] : {std::pair{2, false}, std::pair{1, true}}) {
    ThreadAdapter a;
    a.Reset(threads, enabled);
    RunSteps(a, 3000, [](int t) { return t == 1 ? 0.1e-3 : 1.0e-3; });
    EXPECT_EQ(a.current(), threads);
    EXPECT_EQ(a.switches(), 0);
  }
}

}  // namespace
}  // namespace silo::dem
