# silo::hopper - the experiment of the paper on the DEM core: scene files, building the hopper,
# fill / settle / discharge, measurement and outputs, checkpoints (issue 5).
add_library(silo_hopper
  src/scene.cpp
  src/scene_io.cpp
  src/scene_variants.cpp
  src/hopper_builder.cpp
  src/slot_hopper.cpp
  src/hopper_run.cpp
  src/run_checkpoint.cpp
  src/discharge_measurement.cpp
  src/cohesion_runner.cpp
  src/run_cache.cpp
  src/run_fit.cpp
  src/run_record.cpp
  src/cohesion_calibration.cpp
  src/run_pool.cpp
  src/outlet_reduction.cpp
  src/outlet_verdict.cpp
  src/replicate_reduction.cpp
  src/arching_calibration.cpp
  src/shear_cell.cpp
  src/shear_cell_io.cpp
  src/liggghts_deck_info.cpp
  src/liggghts_export.cpp
  src/liggghts_import.cpp
  src/liggghts_engine.cpp)
add_library(silo::hopper ALIAS silo_hopper)
target_include_directories(silo_hopper PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(silo_hopper PUBLIC silo::dem silo::analysis silo::calibration silo::tomas silo::core PRIVATE fmt::fmt nlohmann_json::nlohmann_json Threads::Threads silo::warnings)
