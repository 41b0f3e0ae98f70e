// The bulk discharge rate of a hopper run: the least-squares slope of the discharged mass m(t)
// over the middle of the discharge, between fractions `lower` and `upper` of the final discharged
// mass. Unlike the steady mass flow of a stationary window (summary.json's mass_flow_steady), it
// exists for bursty cohesive flows and for runs that arch part-way, and it responds smoothly to
// the cohesion energy density, which makes it the identifiable target of the cohesion calibration
// (cohesion_fit.hpp). Input: a DEM run's timeseries.csv (columns `t` [s], `discharged_mass` [kg])
// or a measured discharge curve with those columns (units row optional: s/ms and kg/g).
#pragma once

#include <string>
#include <vector>

namespace silo::calibration {

struct DischargeCurve {
  std::string source;        ///< file name, for messages
  std::vector<double> t;     ///< [s], ascending
  std::vector<double> mass;  ///< cumulative discharged mass [kg], non-decreasing
};

/// Reads `time_column` and `mass_column`; throws silo::InputError naming file, line and column for
/// non-numbers, unknown units, non-ascending time or a decreasing cumulative mass.
DischargeCurve ReadDischargeCurve(const std::string& path, const std::string& time_column = "t",
                                  const std::string& mass_column = "discharged_mass");

struct BulkRate {
  double rate = 0;                ///< slope dm/dt over the window [kg/s]
  double standard_error = 0;      ///< its regression standard error [kg/s] (within-run noise only)
  double t_begin = 0, t_end = 0;  ///< the window [s]
  double final_mass = 0;          ///< largest discharged mass of the curve [kg]
  int points = 0;                 ///< samples in the window
};

/// The slope over lower * M <= m <= upper * M (M the final discharged mass), 0 <= lower < upper
/// <= 1. Throws CalibrationError (tomas_fit.hpp) if nothing was discharged or fewer than 4
/// samples fall in the window (give a finer timeseries interval).
BulkRate BulkMassFlow(const DischargeCurve& curve, double lower = 0.2, double upper = 0.7);

}  // namespace silo::calibration
