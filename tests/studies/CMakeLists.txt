silo_add_test(studies SOURCES study_test.cpp study_shear_test_test.cpp shear_speed_vs_error_test.cpp study_input_test.cpp
  LIBS silo::studies silo::hopper silo::tomas nlohmann_json::nlohmann_json)
