// An outflow curve v(t) to fit: from a DEM run's timeseries.csv (columns `t` and `v_outlet`) or a
// measured curve in CSV with stated columns and units.
//
// Units: if the CSV has a unit row under the header, the time column may be in s or ms and the
// velocity column in m/s or mm/s (converted to SI); any other unit is an error. Without a unit row
// the values are taken as SI. Rows outside [t_min, t_max] are dropped.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace silo::calibration {

struct CurveColumns {
  std::string time_column = "t";             ///< name of the time column [s or ms]
  std::string velocity_column = "v_outlet";  ///< name of the velocity column [m/s or mm/s]
  std::optional<std::string> sigma_column;   ///< optional per-point standard deviation of v [m/s]
  double t_min = 0.0;                        ///< window start [s]
  double t_max = std::numeric_limits<double>::infinity();  ///< window end [s]
};

struct OutflowCurveData {
  std::string source;         ///< file name, for messages
  std::vector<double> t;      ///< [s], ascending
  std::vector<double> v;      ///< [m/s]
  std::vector<double> sigma;  ///< [m/s] per point, or empty (then estimated from the data)
};

/// Reads a curve; throws silo::InputError naming the file, line and column for bad data
/// (non-numbers, NaN, unknown units, non-ascending time, negative sigma).
OutflowCurveData ReadOutflowCurve(const std::string& path, const CurveColumns& columns = {});

/// Robust estimate of the point-to-point noise of a smooth curve [m/s]: the median absolute second
/// difference scaled to a standard deviation (1.4826 MAD / sqrt(6)), which ignores the smooth
/// trend of v(t) and is insensitive to a few outliers.
double EstimateNoise(const std::vector<double>& v);

}  // namespace silo::calibration
