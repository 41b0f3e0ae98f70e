# silo::tomas - continuum models: TOMAS outflow (closed form and CVODES), Beverloo, and the
# Jenike chain from shear tests to b_min (its sources are listed in jenike.cmake).
set(SILO_TOMAS_SOURCES
  src/outflow_parameters.cpp
  src/rate_equation.cpp
  src/drag_law.cpp
  src/closed_form_outflow.cpp
  src/outflow_ode.cpp
  src/outflow_prediction.cpp
  src/outflow_parameters_io.cpp
  src/beverloo.cpp
  # Jenike chain: shear tests -> yield loci -> flow function -> radial stress field -> ff -> b_min
  src/shear_test.cpp
  src/yield_locus.cpp
  src/flow_function.cpp
  src/flowability.cpp
  src/wall_friction.cpp
  src/stress_curve.cpp
  src/shear_test_evaluation.cpp
  src/radial_stress_field.cpp
  src/flow_factor.cpp
  src/enstad_flow_factor.cpp
  src/critical_outlet.cpp
  src/shear_test_material.cpp)

add_library(silo_tomas ${SILO_TOMAS_SOURCES})
add_library(silo::tomas ALIAS silo_tomas)
target_include_directories(silo_tomas PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(silo_tomas
  PUBLIC silo::core
  PRIVATE SUNDIALS::cvodes SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense
          GSL::gsl silo::warnings)
