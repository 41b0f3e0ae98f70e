# silo::dem - the discrete element solver: contact kernels, particles, walls, neighbour lists,
# integration, watchdog, insertion, contact curve and benchmark scenes. The run (Simulation) is a
# coordinator over contact state, list builder, force evaluator and services (simulation.hpp).
add_library(silo_dem
  src/material.cpp
  src/particles.cpp
  src/walls.cpp
  src/kaskas_drag.cpp
  src/contact_history.cpp
  src/huge_page_allocator.cpp
  src/neighbor_list.cpp
  src/contact_list_builder.cpp
  src/periodic.cpp
  src/time_step.cpp
  src/stability_watchdog.cpp
  src/insertion.cpp
  src/integrator.cpp
  src/pair_batch.cpp
  src/openmp_force_evaluator.cpp
  src/reference_force_evaluator.cpp
  src/simulation.cpp
  src/simulation_checkpoint.cpp
  src/simulation_diagnostics.cpp
  src/contact_curve.cpp
  src/benchmark_scene.cpp)
add_library(silo::dem ALIAS silo_dem)
target_include_directories(silo_dem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(silo_dem PUBLIC silo::core OpenMP::OpenMP_CXX PRIVATE fmt::fmt silo::warnings)
# The pair loop is the hot path: optimise it fully, but stay portable (CI runs on another machine):
# x86-64-v2 (SSE4.2, POPCNT) runs on every x86-64 CPU of the last decade; never -march=native.
# Results must not depend on the instruction set: no contraction into fused multiply-adds (the
# batched pair kernel is compiled for several ISAs, pair_batch.cpp), and sqrt without errno so
# that it vectorises (results unchanged: IEEE sqrt either way).
option(SILO_DEM_DISPATCH "Batched DEM pair kernel compiled for AVX-512/AVX2/baseline, picked at run time" ON)
option(SILO_DEM_NATIVE "Build silo::dem for this host's instruction set (-march=native; not portable)" OFF)
set(_silo_x86 $<AND:$<CXX_COMPILER_ID:GNU,Clang>,$<STREQUAL:${CMAKE_SYSTEM_PROCESSOR},x86_64>>)
target_compile_options(silo_dem PRIVATE
  $<$<CONFIG:Release>:-O3>
  $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off -fno-math-errno>
  $<$<AND:${_silo_x86},$<BOOL:${SILO_DEM_NATIVE}>>:-march=native>
  $<$<AND:${_silo_x86},$<NOT:$<BOOL:${SILO_DEM_NATIVE}>>>:-march=x86-64-v2>)
# The batched pair kernel's loop holds selects on comparisons (the Coulomb limit, no-tension),
# and so does the kick-drift loop (the largest displacement since the list build).
# Under GCC's default -ftrapping-math a comparison that may raise an FP exception is not
# executed unconditionally, so only AVX-512 (masked compares) if-converted and vectorised the
# loop, and the AVX2 and baseline variants ran scalar. -fno-trapping-math (Clang's default)
# assumes no one traps on FP exceptions; it reorders or removes no arithmetic, so every value
# stays bitwise the same (tests/dem/pair_batch_test.cpp, integrator_test.cpp), and AVX2 and
# SSE vectorise too.
set_source_files_properties(src/pair_batch.cpp src/integrator.cpp PROPERTIES COMPILE_OPTIONS
  $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-trapping-math>)
if(SILO_DEM_DISPATCH AND NOT SILO_DEM_NATIVE)
  target_compile_definitions(silo_dem PRIVATE SILO_DEM_DISPATCH)
endif()
