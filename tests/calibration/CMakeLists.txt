silo_add_test(calibration SOURCES tomas_fit_test.cpp outflow_curve_test.cpp cohesion_fit_test.cpp
  discharge_rate_test.cpp threshold_search_test.cpp arching_cohesion_test.cpp
  arching_probability_test.cpp
  LIBS silo::calibration Ceres::ceres)
target_include_directories(test_calibration PRIVATE ${PROJECT_SOURCE_DIR}/calibration/src)
