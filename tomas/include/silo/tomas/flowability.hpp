// Jenike's flowability classes of a bulk solid, from the flow-function ratio ffc = sigma_1 /
// sigma_c (Jenike 1964, Utah Engineering Experiment Station Bulletin 123; Schulze, Powders and
// Bulk Solids, 2008, section 3.3.3):
//   ffc < 1 not flowing, 1-2 very cohesive, 2-4 cohesive, 4-10 easy-flowing, > 10 free-flowing.
//
// Contract: ClassifyFlowability is the one place silo turns a (sigma_1, sigma_c) pair into a
// class; every output that names a class (silo jenike, the reports) calls it. It takes the two
// stresses rather than their ratio because sigma_c = 0 (no unconfined strength, ffc infinite) is
// free-flowing, whereas LevelEvaluation::ffc writes 0 for it. The sources give the ranges without
// saying where a boundary value belongs: here it belongs to the better-flowing class above it
// (ffc = 1 is very cohesive, ffc = 10 free-flowing), so each class is [lower, upper).
#pragma once

#include <string>

namespace silo::tomas::jenike {

enum class Flowability { kNotFlowing, kVeryCohesive, kCohesive, kEasyFlowing, kFreeFlowing };

/// Where the classes come from, for a table caption or a note.
inline constexpr const char* kFlowabilitySource = "Jenike 1964; Schulze, Powders and Bulk Solids";

/// The class of ffc = sigma_1 / sigma_c; sigma_1 [Pa] > 0, sigma_c [Pa] >= 0 (0: free-flowing).
/// Throws InvalidParameters for a stress outside those ranges or not finite.
Flowability ClassifyFlowability(double sigma_1, double sigma_c);

/// "not flowing", "very cohesive", "cohesive", "easy-flowing", "free-flowing".
const char* FlowabilityName(Flowability flowability);

/// The class's name with its range of ffc, e.g. "very cohesive (1 <= ffc < 2)".
std::string FlowabilityWithRange(Flowability flowability);

}  // namespace silo::tomas::jenike
