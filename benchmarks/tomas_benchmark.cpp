// Cost of the TOMAS model: one closed-form evaluation of v(t), and one CVODES solve to 10 t76 at
// rtol 1e-8 (with and without forward sensitivities), for the paper's case (models.md section 1).
// Run: build/bin/bench_tomas
#include <benchmark/benchmark.h>

#include "silo/tomas/closed_form_outflow.hpp"
#include "silo/tomas/outflow_ode.hpp"
#include "silo/tomas/outflow_prediction.hpp"

namespace {

using namespace silo::tomas;

void BM_ClosedFormVelocity(benchmark::State& state) {
  const ClosedFormOutflow cf = ClosedFormOutflow::FromRateEquation(BuildRateEquation({}));
  double t = 0.01;
  for (auto _ : state) {
    benchmark::DoNotOptimize(cf.Velocity(t));
    t += 1e-9;
  }
}
BENCHMARK(BM_ClosedFormVelocity);

void SolveTo10T76(benchmark::State& state, DragLaw drag, bool sensitivities) {
  OutflowParameters p;
  p.drag = drag;
  const double t76 = *Predict(p).t76;
  const OutflowOde ode(p);
  OdeOptions options;
  options.relative_tolerance = 1e-8;
  options.sensitivities = sensitivities;
  long steps = 0;
  for (auto _ : state) {
    OdeSolution sol = ode.Solve({10.0 * t76}, options);
    steps = sol.statistics.steps;
    benchmark::DoNotOptimize(sol.v.back());
  }
  state.counters["cvode_steps"] = static_cast<double>(steps);
}

void BM_CvodesLaminar(benchmark::State& s) { SolveTo10T76(s, DragLaw::kLaminar, false); }
void BM_CvodesLaminarSensitivities(benchmark::State& s) {
  SolveTo10T76(s, DragLaw::kLaminar, true);
}
void BM_CvodesKaskas(benchmark::State& s) { SolveTo10T76(s, DragLaw::kKaskas, false); }
BENCHMARK(BM_CvodesLaminar)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CvodesLaminarSensitivities)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CvodesKaskas)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
