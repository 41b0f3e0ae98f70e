// The Jenike material model from an evaluated shear test (shear_test_evaluation.hpp), and the
// whole chain from a shear-test file to b_min for one hopper: what `silo jenike SHEARTEST` does
// without flag overrides, as a library call so that a study can put Jenike's b_min beside the
// outlet reduction's (hopper/study_shear_test.hpp).
//
// Contract: MaterialFromShearTest takes the fitted flow function, phi_e(sigma_1), rho_b(sigma_1)
// where every level has a bulk density, and phi_x(sigma_w) where the test has wall points.
// It throws InputError naming `source` when the test has fewer than 2 consolidation levels (no
// flow function). A missing bulk density or missing wall points stay empty: the caller gives
// them (flags) or ComputeCriticalOutlet refuses.
#pragma once

#include <optional>
#include <string>

#include "silo/tomas/critical_outlet.hpp"
#include "silo/tomas/shear_test.hpp"
#include "silo/tomas/shear_test_evaluation.hpp"

namespace silo::tomas::jenike {

MaterialModel MaterialFromShearTest(const ShearTestEvaluation& evaluation,
                                    const std::string& source);

/// A shear test carried through the Jenike chain for one hopper.
struct ShearTestOutlet {
  ShearTest test;
  ShearTestEvaluation evaluation;
  MaterialModel material;
  CriticalOutletResult outlet;
};

/// Evaluates `test` (built in code or read from `source`, which errors name) and computes the
/// critical outlet of a `shape` hopper of `half_angle` [rad]; the same refusals as below.
ShearTestOutlet EvaluateShearTestOutlet(ShearTest test, const std::string& source,
                                        HopperShape shape, double half_angle,
                                        const CriticalOutletOptions& options = {},
                                        const ShearTestEvaluationOptions& evaluation_options = {});

/// Reads `path` (docs/jenike.md), evaluates it and computes the critical outlet of a `shape`
/// hopper of `half_angle` [rad]. Throws InputError (file, level) for a test the chain cannot
/// use: fewer than 2 levels, no bulk density, no wall points.
ShearTestOutlet EvaluateShearTestFile(const std::string& path, HopperShape shape, double half_angle,
                                      const CriticalOutletOptions& options = {},
                                      const ShearTestEvaluationOptions& evaluation_options = {});

}  // namespace silo::tomas::jenike
