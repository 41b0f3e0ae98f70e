// Run-time dispatch of the batched pair kernel (pair_batch.hpp): the function is compiled for
// AVX-512, AVX2 and the portable baseline (x86-64-v2) and the loader picks the widest the CPU
// has (GCC/Clang `target_clones`, an ifunc), so the default build stays portable and still uses
// the host's vector width. SILO_DEM_DISPATCH=OFF (CMake) builds the baseline only. Every variant
// computes bitwise the same results: IEEE +, -, *, /, sqrt lane by lane and no fused
// multiply-adds (-ffp-contract=off on silo_dem), which tests/dem/pair_batch_test.cpp checks.
// This file is built with -fno-trapping-math (dem/CMakeLists.txt): without it GCC if-converts
// the kernel's selects only under AVX-512 masks, and the AVX2 and baseline variants ran scalar.
#include "silo/dem/pair_batch.hpp"

#include "isa_clones.hpp"

namespace silo::dem {

namespace {
template <class Cohesion>
void Dispatch(bool uniform, bool monodisperse, PairBatch& b, const PairBatchParticles& q,
              const PairParameters* params, const ContactSettings& s, double dt) {
  if (uniform && monodisperse)
    EvaluatePairBatchSimd<Cohesion, true, true>(b, q, params, s, dt);
  else if (uniform)
    EvaluatePairBatchSimd<Cohesion, true>(b, q, params, s, dt);
  else if (monodisperse)
    EvaluatePairBatchSimd<Cohesion, false, true>(b, q, params, s, dt);
  else
    EvaluatePairBatchSimd<Cohesion, false>(b, q, params, s, dt);
}
}  // namespace

std::size_t PairBatchLanes() {
#if defined(SILO_DEM_DISPATCH) && defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  // The loader's choice for target_clones("arch=x86-64-v4", "avx2", "default"): AVX-512 F, BW,
  // CD, DQ, VL gives 8 doubles per vector, AVX2 4, the baseline (SSE2) 2.
  __builtin_cpu_init();
  const bool v4 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
                  __builtin_cpu_supports("avx512cd") && __builtin_cpu_supports("avx512dq") &&
                  __builtin_cpu_supports("avx512vl");
  if (v4) return 8;
  return __builtin_cpu_supports("avx2") ? 4 : 2;
#elif defined(__AVX512F__)
  return 8;
#elif defined(__AVX__)
  return 4;
#elif defined(__SSE2__) || defined(__aarch64__)
  return 2;
#else
  return 1;
#endif
}

SILO_DEM_CLONES
void EvaluatePairBatch(CohesionChoice cohesion, bool uniform, bool monodisperse, PairBatch& b,
                       const PairBatchParticles& q, const PairParameters* params,
                       const ContactSettings& s, double dt) {
  switch (cohesion) {
    case CohesionChoice::kNone:
      Dispatch<NoCohesion>(uniform, monodisperse, b, q, params, s, dt);
      break;
    case CohesionChoice::kSjkr:
      Dispatch<CohesionSjkr>(uniform, monodisperse, b, q, params, s, dt);
      break;
    case CohesionChoice::kSjkr2:
      Dispatch<CohesionSjkr2>(uniform, monodisperse, b, q, params, s, dt);
      break;
  }
}

}  // namespace silo::dem
