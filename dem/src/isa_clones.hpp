// SILO_DEM_CLONES: compile a hot loop for AVX-512, AVX2 and the portable baseline (GCC/Clang
// `target_clones`, an ifunc the loader resolves to the widest the CPU has), so that the default
// build stays portable and still uses the host's vector width. Every variant computes bitwise
// the same: silo_dem is built without fused multiply-adds (-ffp-contract=off, dem/CMakeLists.txt)
// and the loops hold IEEE +, -, *, /, sqrt lane by lane. SILO_DEM_DISPATCH=OFF (CMake) builds
// the baseline only. Private to dem/src.
#pragma once

#if defined(SILO_DEM_DISPATCH) && defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define SILO_DEM_CLONES __attribute__((target_clones("arch=x86-64-v4", "avx2", "default"), flatten))
#else
#define SILO_DEM_CLONES __attribute__((flatten))
#endif
