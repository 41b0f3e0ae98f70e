#include "silo/tomas/shear_test_material.hpp"

#include <utility>

#include "silo/core/error.hpp"

namespace silo::tomas::jenike {

MaterialModel MaterialFromShearTest(const ShearTestEvaluation& evaluation,
                                    const std::string& source) {
  if (!evaluation.flow_function)
    throw InputError(InputLocation{source, 0}, "level", std::to_string(evaluation.levels.size()),
                     "a flow function needs at least 2 consolidation levels");
  MaterialModel m;
  m.flow_function = evaluation.flow_function->chosen;
  m.sigma_1_min = evaluation.flow_function->sigma_1_min;
  m.sigma_1_max = evaluation.flow_function->sigma_1_max;
  m.phi_e = evaluation.phi_e;
  if (evaluation.bulk_density) m.bulk_density = *evaluation.bulk_density;
  if (evaluation.wall) m.phi_x = evaluation.wall->phi_x;
  return m;
}

ShearTestOutlet EvaluateShearTestOutlet(ShearTest test, const std::string& source,
                                        HopperShape shape, double half_angle,
                                        const CriticalOutletOptions& options,
                                        const ShearTestEvaluationOptions& evaluation_options) {
  ShearTestOutlet r{std::move(test), {}, {}, {}};
  r.evaluation = EvaluateShearTest(r.test, evaluation_options);
  r.material = MaterialFromShearTest(r.evaluation, source);
  if (r.material.bulk_density.empty())
    throw InputError(InputLocation{source, 0}, "bulk_density", "",
                     "every level needs a bulk density for b_min = H sigma_c / (rho_b g)");
  if (r.material.phi_x.empty())
    throw InputError(InputLocation{source, 0}, "wall", "",
                     "wall points are needed for phi_x (the flow factor)");
  r.outlet = ComputeCriticalOutlet(shape, half_angle, r.material, options);
  return r;
}

ShearTestOutlet EvaluateShearTestFile(const std::string& path, HopperShape shape, double half_angle,
                                      const CriticalOutletOptions& options,
                                      const ShearTestEvaluationOptions& evaluation_options) {
  return EvaluateShearTestOutlet(ReadShearTestFile(path), path, shape, half_angle, options,
                                 evaluation_options);
}

}  // namespace silo::tomas::jenike
