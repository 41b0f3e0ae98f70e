// How many threads Simulation::Step() runs its next step on: all of them (`threads`) or one.
// The force backend's chunks are fixed by `threads` (OpenMpForceEvaluator), and one thread then
// computes every chunk in order, into the same buffers, summed in the same order: the step's
// result is bitwise the same on 1 thread as on `threads`, so the count may follow the machine.
// One thread is faster for small scenes, where the barriers cost more than the work they share
// (bench packing, 1,000 particles: 1.27e7-1.31e7 particle-steps/s on one thread, 8.9e6 on two),
// and can be when another process holds a core, as a step on two threads waits at each barrier
// for the descheduled thread.
//
// Every `period` steps the adapter times kProbe steps on the other count against the last kProbe
// steps on the current one, and switches when the other count took at most kMargin of the time.
// The margin is wide (10 %) because a wrong switch on a quiet machine costs a whole period at a
// fraction of the speed, and 20-step windows on this VM scatter by several per cent. Each probe
// that keeps the count doubles the period, up to kMaxPeriod, so that the probing costs a long
// run on a quiet machine well under 1 %. Steps with a list rebuild are not timed (they are
// slower for another reason). The decisions follow wall time, so they differ from run to run;
// the results do not.
#pragma once

#include <algorithm>
#include <cstdint>

namespace silo::dem {

class ThreadAdapter {
 public:
  static constexpr int kFirstPeriod = 400;  ///< steps before the first probe
  static constexpr int kMaxPeriod = 12800;  ///< longest stretch between probes [steps]
  static constexpr int kProbe = 20;         ///< steps timed on each count
  static constexpr double kMargin = 0.90;   ///< the other count must take this fraction or less

  /// `threads`: the backend's count; `enabled` false (or threads == 1) keeps it always.
  void Reset(int threads, bool enabled) {
    *this = ThreadAdapter{};
    threads_ = threads;
    current_ = threads;
    enabled_ = enabled && threads > 1;
  }
  /// Threads for the next step: `threads` or 1.
  int Next() const { return probing_ ? Other() : current_; }
  /// The step just run took `seconds`; `rebuilt`: it built the lists (not timed).
  void Record(double seconds, bool rebuilt) {
    if (!enabled_ || rebuilt) return;
    if (probing_) {
      probe_seconds_ += seconds;
      if (++probe_steps_ < kProbe) return;
      // The other count wins only when clearly faster over the same number of steps.
      if (probe_seconds_ < kMargin * recent_seconds_) {
        current_ = Other();
        period_ = kFirstPeriod;
        ++switches_;
      } else {
        period_ = std::min(2 * period_, kMaxPeriod);
      }
      probing_ = false;
      steps_ = 0;
      recent_seconds_ = 0.0;
      return;
    }
    ++steps_;
    if (steps_ > period_ - kProbe) recent_seconds_ += seconds;  // the last kProbe of the stretch
    if (steps_ >= period_) {
      probing_ = true;
      probe_steps_ = 0;
      probe_seconds_ = 0.0;
    }
  }
  int switches() const { return switches_; }  ///< times the count changed
  int current() const { return current_; }

 private:
  int Other() const { return current_ == threads_ ? 1 : threads_; }
  int threads_ = 1, current_ = 1;
  bool enabled_ = false, probing_ = false;
  int period_ = kFirstPeriod, steps_ = 0, probe_steps_ = 0, switches_ = 0;
  double recent_seconds_ = 0.0, probe_seconds_ = 0.0;
};

}  // namespace silo::dem
