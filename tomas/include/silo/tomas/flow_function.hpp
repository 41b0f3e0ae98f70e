// The flow function sigma_c(sigma_1) across consolidation levels (Jenike; models.md section 2).
//
// Contract: FitFlowFunction fits two models to the (sigma_1, sigma_c) points of >= 2 levels:
//   linear     sigma_c = intercept + slope sigma_1                (ordinary least squares)
//   power law  sigma_c = coefficient (sigma_1 / 1 kPa)^exponent   (least squares in log-log; only
//              when every sigma_c > 0)
// and chooses one (FlowFunctionChoice::kAuto: the smaller root-mean-square residual in sigma_c, the
// linear fit on a tie or when the power law is unavailable). The choice and the reason are
// reported. ffc = sigma_1 / sigma_c classifies flowability on Jenike's scale: flowability.hpp.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace silo::tomas::jenike {

enum class FlowFunctionModel { kLinear, kPowerLaw };
enum class FlowFunctionChoice { kAuto, kLinear, kPowerLaw };

struct FlowFunction {
  FlowFunctionModel model = FlowFunctionModel::kLinear;
  double intercept = 0;     ///< linear: sigma_c at sigma_1 = 0 [Pa]
  double slope = 0;         ///< linear: d sigma_c / d sigma_1 [-]
  double coefficient = 0;   ///< power law: sigma_c at sigma_1 = 1 kPa [Pa]
  double exponent = 0;      ///< power law: exponent [-]
  double rms_residual = 0;  ///< of the fit to the points it came from [Pa]

  static FlowFunction Linear(double intercept, double slope);
  static FlowFunction PowerLaw(double coefficient, double exponent);
  double operator()(double sigma_1) const;  ///< sigma_c [Pa] at `sigma_1` [Pa] (>= 0)
  std::string Describe() const;             ///< e.g. "sigma_c = 512 Pa + 0.17 sigma_1"
};

struct FlowFunctionPoint {
  double sigma_1 = 0;  ///< major consolidation stress [Pa]
  double sigma_c = 0;  ///< unconfined yield strength [Pa]
};

struct FlowFunctionFits {
  FlowFunction linear;
  std::optional<FlowFunction> power_law;
  FlowFunction chosen;
  std::string reason;      ///< why `chosen` was taken
  double sigma_1_min = 0;  ///< data range [Pa]
  double sigma_1_max = 0;  ///< data range [Pa]
};

FlowFunctionChoice ParseFlowFunctionChoice(const std::string& name);  ///< auto|linear|power
const char* FlowFunctionModelName(FlowFunctionModel model);           ///< "linear" | "power law"

/// Throws InvalidParameters for < 2 points, sigma_1 <= 0, sigma_c < 0, equal sigma_1, or a power
/// law asked for where it cannot be fitted.
FlowFunctionFits FitFlowFunction(const std::vector<FlowFunctionPoint>& points,
                                 FlowFunctionChoice choice = FlowFunctionChoice::kAuto);

}  // namespace silo::tomas::jenike
