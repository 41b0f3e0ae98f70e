#include "silo/tomas/flowability.hpp"

#include <fmt/format.h>

#include <cmath>

#include "silo/core/error.hpp"

namespace silo::tomas::jenike {
namespace {

// The lower bound of ffc of each class above "not flowing", in the enum's order (Jenike 1964).
constexpr double kLowerBound[] = {1.0, 2.0, 4.0, 10.0};

}  // namespace

Flowability ClassifyFlowability(double sigma_1, double sigma_c) {
  if (!(std::isfinite(sigma_1) && sigma_1 > 0))
    throw InvalidParameters(
        fmt::format("ClassifyFlowability: sigma_1 = {:g} Pa, must be finite and > 0", sigma_1));
  if (!(std::isfinite(sigma_c) && sigma_c >= 0))
    throw InvalidParameters(
        fmt::format("ClassifyFlowability: sigma_c = {:g} Pa, must be finite and >= 0", sigma_c));
  if (sigma_c == 0) return Flowability::kFreeFlowing;  // no unconfined strength: ffc infinite
  const double ffc = sigma_1 / sigma_c;
  int level = 0;
  for (double bound : kLowerBound) level += ffc >= bound;
  return static_cast<Flowability>(level);
}

const char* FlowabilityName(Flowability flowability) {
  switch (flowability) {
    case Flowability::kNotFlowing:
      return "not flowing";
    case Flowability::kVeryCohesive:
      return "very cohesive";
    case Flowability::kCohesive:
      return "cohesive";
    case Flowability::kEasyFlowing:
      return "easy-flowing";
    case Flowability::kFreeFlowing:
      return "free-flowing";
  }
  return "?";
}

std::string FlowabilityWithRange(Flowability flowability) {
  const int i = static_cast<int>(flowability);
  const char* name = FlowabilityName(flowability);
  if (i == 0) return fmt::format("{} (ffc < {:g})", name, kLowerBound[0]);
  if (i == 4) return fmt::format("{} (ffc >= {:g})", name, kLowerBound[3]);
  return fmt::format("{} ({:g} <= ffc < {:g})", name, kLowerBound[i - 1], kLowerBound[i]);
}

}  // namespace silo::tomas::jenike
