# silo::reports - self-contained HTML reports with inline SVG plots (issue 7): a plot description
# rendered by gnuplot's SVG terminal, an HTML page builder, and the report of one hopper run.
add_library(silo_reports
  src/svg_plot.cpp
  src/html_report.cpp
  src/run_report.cpp
  src/study_report.cpp
  src/arching_report.cpp
  src/shear_test_report.cpp)
add_library(silo::reports ALIAS silo_reports)
target_include_directories(silo_reports PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(silo_reports PUBLIC silo::core silo::hopper silo::studies
  PRIVATE silo::calibration silo::tomas fmt::fmt nlohmann_json::nlohmann_json silo::warnings)
target_compile_definitions(silo_reports PRIVATE SILO_VERSION="${PROJECT_VERSION}")
