# silo::studies - what a user runs: a study file's cases, outlet reduction, fill check,
# speed-vs-error and shear tests over the experiment's runs (hopper/), with the run cache; and the
# `silo` command-line program (build/bin/silo, cli/). Scenes and studies are data files here.
if(TARGET silo::hopper)  # studies run DEM (SILO_WITH_DEM)
  add_library(silo_studies src/study.cpp src/study_shear_test.cpp src/shear_speed_vs_error.cpp)
  add_library(silo::studies ALIAS silo_studies)
  target_include_directories(silo_studies PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(silo_studies PUBLIC silo::hopper silo::calibration silo::tomas silo::core
    PRIVATE fmt::fmt nlohmann_json::nlohmann_json silo::warnings)
endif()

set(SILO_CLI_SOURCES
  cli/main.cpp
  cli/common_options.cpp
  cli/outflow_flags.cpp
  cli/tomas_command.cpp
  cli/calibrate_command.cpp
  cli/jenike_command.cpp
  cli/scene_parameters.cpp)
add_executable(silo ${SILO_CLI_SOURCES})
target_include_directories(silo PRIVATE cli)
target_link_libraries(silo PRIVATE silo::calibration silo::tomas silo::core CLI11::CLI11 nlohmann_json::nlohmann_json
  fmt::fmt silo::warnings)
if(TARGET silo::hopper)  # the DEM modules (SILO_WITH_DEM)
  target_sources(silo PRIVATE cli/run_summary_text.cpp cli/dem_command.cpp cli/dem_run_command.cpp cli/dem_shear_test_command.cpp cli/dem_liggghts_command.cpp cli/calibrate_cohesion_command.cpp
    cli/report_command.cpp cli/study_command.cpp)
  target_link_libraries(silo PRIVATE silo::dem silo::hopper silo::studies silo::reports)
  target_compile_definitions(silo PRIVATE SILO_HAVE_DEM)
endif()
