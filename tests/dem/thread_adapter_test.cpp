// ThreadAdapter (thread_adapter.hpp) on scripted step times: it keeps the backend's count while
// that is as fast, moves to one thread when one thread is clearly faster and back when the
// machine frees up, ignores list-rebuild steps, and stays put when disabled.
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
  // Probing costs: 20 steps per stretch, stretches doubling from 400 to 12,800 steps.
  EXPECT_LT(one_thread_steps, 0.01 * 20000 + 2 * ThreadAdapter::kProbe);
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

TEST(ThreadAdapter, NoiseWithinTheMarginDoesNotSwitch) {
  ThreadAdapter a;
  a.Reset(2, true);
  RunSteps(a, 5000, [](int t) { return t == 2 ? 1.0e-3 : 0.95e-3; });  // 5 %: within the 10 %
  EXPECT_EQ(a.switches(), 0);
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
