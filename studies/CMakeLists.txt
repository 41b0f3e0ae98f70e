# The `silo` command-line program (build/bin/silo); scenes and studies are data files here.
set(SILO_CLI_SOURCES
  cli/main.cpp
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
  target_sources(silo PRIVATE cli/dem_command.cpp cli/dem_run_command.cpp cli/dem_shear_test_command.cpp cli/dem_liggghts_command.cpp cli/calibrate_cohesion_command.cpp
    cli/report_command.cpp cli/study_command.cpp)
  target_link_libraries(silo PRIVATE silo::dem silo::hopper silo::reports)
  target_compile_definitions(silo PRIVATE SILO_HAVE_DEM)
endif()
