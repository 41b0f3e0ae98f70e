// How many threads Simulation::Step() runs its next step on: all of them (`threads`) or one.
// The force backend's chunks are fixed by `threads` (OpenMpForceEvaluator), and one thread then
// computes every chunk in order, into the same buffers, summed in the same order: the step's
// result is bitwise the same on 1 thread as on `threads`, so the count may follow the machine.
// One thread is faster for small scenes, where the barriers cost more than the work they share
// (bench packing, 1,000 particles: 1.27e7-1.31e7 particle-steps/s on one thread, 8.9e6 on two),
// and can be when another process holds a core, as a step on two threads waits at each barrier
// for the descheduled thread.
//
// Every `period` steps the adapter times L steps on the other count (a probe) and compares their
// mean step time with the reference: the mean of the last kReference (100) steps on the current
// count. The reference is long because this VM's host stalls one vCPU now and then for a few
// milliseconds: over the last 20 steps only, such a stall made two threads look no faster than
// one on a quiet machine in 2 of 3 bench runs (ninth pass), and each wrong switch cost about
// 100 steps on one thread. L is kProbe (20) steps, or fewer when steps are long: as many as take
// about kProbeSeconds (50 ms, some ten scheduler slices when two processes share a CPU), at least
// kMinProbe (at 200,000 particles a step takes 25-40 ms, and 20 steps on one thread would cost a
// 220-step bench about 4 % of its two-thread figure). The two directions have margins of their
// own:
// - from all threads to one (kMarginDown = 1.0): one thread takes over as soon as it is no slower.
//   On a quiet machine one thread is far slower (bench, 20,000 particles: 1.4-1.7x the time of
//   two). Under a competitor the two counts are about even, and a tie is one thread's to win: at
//   the same speed it leaves a core to the other process, and a step on two threads is at the
//   mercy of the descheduled one (eighth pass, with a 10 % margin both ways: 0.90x one thread).
// - from one thread back to all (kMarginUp = 0.90): all threads must take at most 90 % of the
//   time, so that a tie does not flip the count back and forth.
// A probe that is clearly decided (kDecided: 25 % slower than the pace that would just win, or,
// for a probe of one thread, 25 % faster) ends after kMinProbe steps. The first probe comes after
// kFirstProbe (40) steps: a competitor is usually there from the start of a run, and every step on
// two threads then costs; not sooner, since the first steps are slower (cold caches). After a
// switch the next probe comes after kPeriod (100) steps, so that a wrong switch is soon undone.
// Each probe that keeps the count doubles the period, up to kMaxPeriod, so that probing costs a
// long run on a quiet machine well under 1 %. Steps with a list rebuild are not timed (they are
// slower for another reason). The decisions follow wall time, so they differ from run to run;
// the results do not.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace silo::dem {

class ThreadAdapter {
 public:
  static constexpr int kFirstProbe = 40;         ///< steps before the first probe
  static constexpr int kPeriod = 100;            ///< stretch after a switch or the first probe
  static constexpr int kMaxPeriod = 12800;       ///< longest stretch between probes [steps]
  static constexpr int kProbe = 20;              ///< most steps timed on the other count
  static constexpr int kReference = 100;         ///< steps of the current count's reference
  static constexpr int kMinProbe = 5;            ///< fewest steps timed on the other count
  static constexpr double kProbeSeconds = 0.05;  ///< wall time a probe aims at [s]
  static constexpr double kMarginDown = 1.00;    ///< one thread wins at this fraction of the time
  static constexpr double kMarginUp = 0.90;      ///< all threads win back at this fraction
  static constexpr double kDecided = 1.25;       ///< a probe this far from the bar ends early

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
    if (!enabled_) return;
    one_thread_steps_ += Next() == 1;
    if (rebuilt) return;
    if (probing_) {
      probe_seconds_ += seconds;
      ++probe_steps_;
      // Per step, against the reference: one thread wins a tie, all threads must be clearly faster.
      const double margin = Other() == 1 ? kMarginDown : kMarginUp;
      // A probe that is clearly decided ends after kMinProbe steps: its pace is kDecided times
      // slower than the pace that would just win, or, for one thread, kDecided times faster.
      // Each probe costs its steps at the slower count's speed (quiet machine: one thread at
      // 0.6-0.7x of two; with a competitor, two at 0.9-1.0x of one, eighth pass), and so does
      // every step before a due switch. All threads win back only over the full probe: in a few
      // steps under a competitor they may catch a window where the scheduler runs both (measured:
      // a 0.77x run that went back to two threads for 100 steps at a time).
      const double pace = probe_seconds_ / probe_steps_;  // [s per step]
      const double bar = margin * reference_pace_;
      const bool early = probe_steps_ >= kMinProbe && probe_steps_ < probe_length_;
      const bool losing = early && pace > kDecided * bar;
      const bool winning = early && Other() == 1 && kDecided * pace < bar;
      if (!losing && !winning && probe_steps_ < probe_length_) return;
      if (winning || (!losing && pace <= bar)) {
        current_ = Other();
        period_ = kPeriod;
        ++switches_;
      } else {
        period_ = std::clamp(2 * period_, kPeriod, kMaxPeriod);
      }
      probing_ = false;
      steps_ = 0;
      return;
    }
    recent_[steps_ % kReference] = seconds;  // the last kReference steps of the stretch
    ++steps_;
    if (steps_ >= period_) StartProbe();
  }
  int switches() const { return switches_; }  ///< times the count changed
  int current() const { return current_; }
  /// Steps recorded that ran on one thread (probes included).
  long long one_thread_steps() const { return one_thread_steps_; }

 private:
  int Other() const { return current_ == threads_ ? 1 : threads_; }
  // The reference pace, the mean of the stretch's last kReference steps (40 before the first
  // probe), and from it the probe's length L.
  void StartProbe() {
    const int have = std::min(steps_, kReference);  // period_ >= kFirstProbe: at least 40
    double sum = 0.0;
    for (int u = 0; u < have; ++u) sum += recent_[u];
    reference_pace_ = have > 0 ? sum / have : 0.0;
    const int wanted = reference_pace_ > 0.0
                           ? static_cast<int>(std::ceil(kProbeSeconds / reference_pace_))
                           : kProbe;
    probe_length_ = std::clamp(wanted, kMinProbe, kProbe);
    probing_ = true;
    probe_steps_ = 0;
    probe_seconds_ = 0.0;
  }
  int threads_ = 1, current_ = 1;
  bool enabled_ = false, probing_ = false;
  int period_ = kFirstProbe, steps_ = 0, probe_steps_ = 0, probe_length_ = kProbe, switches_ = 0;
  long long one_thread_steps_ = 0;
  double reference_pace_ = 0.0, probe_seconds_ = 0.0;  ///< [s per step], [s]
  double recent_[kReference] = {};  ///< step times, a ring over the stretch's steps [s]
};

}  // namespace silo::dem
