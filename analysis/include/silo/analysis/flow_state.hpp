// Reading a discharge time series the way the paper does:
//  - the stationary window of the outlet velocity (for steady values and Fig. 7's averaging),
//    detected automatically: the longest stretch of the flowing period (before the hopper runs
//    empty) in which the smoothed velocity stays within a relative band around its mean, so that
//    agglomerate bursts before or after the plateau are left out;
//  - no-flow detection with the paper's criterion: the mean axial velocity stays below a critical
//    value for a hold time ("arched at t = ..."), instead of running to a time limit.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace silo::analysis {

struct StationaryWindowOptions {
  double relative_band = 0.10;    ///< allowed |v_smooth - mean| / mean [-]
  int smoothing_samples = 5;      ///< centred moving average width [samples], odd
  double min_duration = 0.0;      ///< shortest acceptable window [s]
  double flowing_fraction = 0.2;  ///< the flow has ended once v < this * max v [-]

  bool IsValid(std::string* error) const;
};

struct StationaryWindow {
  bool found = false;
  std::size_t first = 0, last = 0;  ///< sample indices, inclusive
  double t_start = 0, t_end = 0;    ///< [s]
  double mean = 0, stddev = 0;      ///< of the raw values in the window [m/s]
  std::string reason;               ///< why none was found
};

/// t ascending [s], v the outlet velocity [m/s].
StationaryWindow DetectStationaryWindow(const std::vector<double>& t, const std::vector<double>& v,
                                        const StationaryWindowOptions& options = {});

/// The paper's no-flow criterion (mean axial velocity below v_critical for hold_time).
class NoFlowDetector {
 public:
  NoFlowDetector(double v_critical, double hold_time);  ///< [m/s], [s]
  /// Feed samples in time order; returns true once no-flow is established.
  bool Update(double t, double mean_axial_velocity);
  bool arched() const { return arched_; }
  /// Time at which the velocity fell below v_critical for good [s] (valid once arched()).
  double arched_at() const { return below_since_.value_or(0.0); }
  /// State for checkpoints: when the velocity last fell below v_critical (if it is below).
  std::optional<double> below_since() const { return below_since_; }
  void Restore(std::optional<double> below_since, bool arched) {
    below_since_ = below_since;
    arched_ = arched;
  }

 private:
  double v_critical_, hold_time_;
  std::optional<double> below_since_;
  bool arched_ = false;
};

}  // namespace silo::analysis
