# silo::analysis - measuring a discharge: outlet meters, radial profile, stationary window and
# no-flow detection, coarse-graining (r-z and x-z), VTK output (issue 5).
# It works on plain particle arrays (ParticleView), so it does not depend on the solver's storage.
add_library(silo_analysis
  src/particle_view.cpp
  src/outlet_meter.cpp
  src/flow_state.cpp
  src/coarse_graining.cpp
  src/vtk_writer.cpp)
add_library(silo::analysis ALIAS silo_analysis)
target_include_directories(silo_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(silo_analysis PUBLIC silo::core PRIVATE GSL::gsl fmt::fmt silo::warnings)
