silo_add_test(reports SOURCES html_report_test.cpp svg_plot_test.cpp run_report_test.cpp study_report_test.cpp study_report_hardening_test.cpp
  LIBS silo::reports silo::studies silo::hopper silo::core nlohmann_json::nlohmann_json fmt::fmt)
target_compile_definitions(test_reports PRIVATE SILO_TEST_BINARY_DIR="${CMAKE_BINARY_DIR}")
