#include "silo/analysis/flow_state.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "silo/core/error.hpp"
#include "silo/core/validation.hpp"

namespace silo::analysis {

bool StationaryWindowOptions::IsValid(std::string* error) const {
  return Check(error, relative_band > 0 && relative_band < 1, "relative_band", relative_band,
               "must be in (0, 1)") &&
         Check(error, smoothing_samples >= 1 && smoothing_samples % 2 == 1, "smoothing_samples",
               smoothing_samples, "must be odd and >= 1") &&
         Check(error, min_duration >= 0, "min_duration", min_duration, "must be >= 0 [s]") &&
         Check(error, flowing_fraction > 0 && flowing_fraction < 1, "flowing_fraction",
               flowing_fraction, "must be in (0, 1)");
}

StationaryWindow DetectStationaryWindow(const std::vector<double>& t, const std::vector<double>& v,
                                        const StationaryWindowOptions& o) {
  RequireValid(o);
  if (t.size() != v.size()) throw Error("DetectStationaryWindow: t and v differ in length");
  StationaryWindow w;
  const std::size_t n = v.size();
  if (n < static_cast<std::size_t>(o.smoothing_samples) + 2) {
    w.reason = "too few samples (" + std::to_string(n) + ")";
    return w;
  }
  const double v_max = *std::max_element(v.begin(), v.end());
  if (!(v_max > 0)) {
    w.reason = "no outflow (max velocity <= 0)";
    return w;
  }
  // End of the flowing period: the last sample above flowing_fraction * max.
  std::size_t end = n - 1;
  while (end > 0 && v[end] < o.flowing_fraction * v_max) --end;
  // Centred moving average.
  const int h = o.smoothing_samples / 2;
  std::vector<double> smooth(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i >= static_cast<std::size_t>(h) ? i - h : 0;
    const std::size_t b = std::min(n - 1, i + h);
    double s = 0;
    for (std::size_t k = a; k <= b; ++k) s += v[k];
    smooth[i] = s / double(b - a + 1);
  }
  // Trim the tail where the hopper runs empty: compare with the median of the later half of the
  // flowing period (a robust plateau level).
  std::vector<double> late(v.begin() + end / 2, v.begin() + end + 1);
  std::nth_element(late.begin(), late.begin() + late.size() / 2, late.end());
  const double level = late[late.size() / 2];
  while (end > 2 && std::abs(smooth[end] - level) > o.relative_band * level) --end;
  // The longest window [first, last] within the flowing period whose smoothed velocity stays in
  // the band around the window's mean (bursts before or after it are left out). O(n^2): for each
  // last sample, grow the window backwards keeping the running sum, minimum and maximum.
  std::size_t best_first = 0, best_last = 0;
  double best_duration = -1.0, best_mean = 0.0;
  for (std::size_t last = 2; last <= end; ++last) {
    double sum = 0, lo = smooth[last], hi = smooth[last];
    for (std::size_t first = last + 1; first-- > 0;) {
      sum += v[first];
      lo = std::min(lo, smooth[first]);
      hi = std::max(hi, smooth[first]);
      const double mean = sum / double(last - first + 1);
      if (!(mean > 0)) continue;
      if (hi - mean > o.relative_band * mean || mean - lo > o.relative_band * mean) {
        // Growing only widens [lo, hi], and no mean exceeds v_max: no longer window can fit.
        if (hi - lo > 2.0 * o.relative_band * v_max) break;
        continue;
      }
      const double duration = t[last] - t[first];
      if (last - first >= 2 && duration >= best_duration) {
        best_duration = duration;
        best_first = first;
        best_last = last;
        best_mean = mean;
      }
    }
  }
  if (best_duration >= o.min_duration && best_duration >= 0) {
    double var = 0;
    for (std::size_t k = best_first; k <= best_last; ++k)
      var += (v[k] - best_mean) * (v[k] - best_mean);
    w.found = true;
    w.first = best_first;
    w.last = best_last;
    w.t_start = t[best_first];
    w.t_end = t[best_last];
    w.mean = best_mean;
    w.stddev = std::sqrt(var / double(best_last - best_first + 1));
    return w;
  }
  w.reason = "the outlet velocity never settles within +-" + std::to_string(o.relative_band * 100) +
             " % of its mean for at least " + std::to_string(o.min_duration) + " s";
  return w;
}

NoFlowDetector::NoFlowDetector(double v_critical, double hold_time)
    : v_critical_(v_critical), hold_time_(hold_time) {
  if (!(v_critical > 0) || !(hold_time > 0))
    throw InvalidParameters("NoFlowDetector: v_critical = " + std::to_string(v_critical) +
                            " m/s and hold_time = " + std::to_string(hold_time) + " s must be > 0");
}

bool NoFlowDetector::Update(double t, double v) {
  if (arched_) return true;
  if (std::abs(v) < v_critical_) {
    if (!below_since_) below_since_ = t;
    if (t - *below_since_ >= hold_time_) arched_ = true;
  } else {
    below_since_.reset();
  }
  return arched_;
}

}  // namespace silo::analysis
