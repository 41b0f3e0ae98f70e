# silo::calibration - Ceres fits: TOMAS (t76, b_min, drag) to an outflow curve (issue 6).
add_library(silo_calibration
  src/outflow_curve.cpp
  src/tomas_residuals.cpp
  src/tomas_fit.cpp
  src/cohesion_fit.cpp
  src/discharge_rate.cpp
  src/threshold_search.cpp
  src/arching_cohesion.cpp
  src/replicate_design.cpp
  src/arching_probability.cpp)
add_library(silo::calibration ALIAS silo_calibration)
target_include_directories(silo_calibration PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(silo_calibration PUBLIC silo::tomas silo::core PRIVATE Ceres::ceres GSL::gsl Eigen3::Eigen silo::warnings)
