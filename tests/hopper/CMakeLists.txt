silo_add_test(hopper SOURCES scene_io_test.cpp hopper_run_test.cpp slot_run_test.cpp
  cohesion_runner_test.cpp outlet_reduction_test.cpp hardening_test.cpp arching_calibration_test.cpp
  cohesion_calibration_test.cpp run_record_test.cpp discharge_measurement_test.cpp
  outlet_verdict_test.cpp replicate_reduction_test.cpp
  LIBS silo::studies silo::hopper silo::tomas)
# run_checkpoint.hpp is private to the run (hopper/src); the measurement's restore test writes and
# reads its sections through a checkpoint file as the run does.
target_include_directories(test_hopper PRIVATE ${PROJECT_SOURCE_DIR}/hopper/src)
add_test(NAME hopper.restart_bit_identical
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/restart_test.sh $<TARGET_FILE:silo>
          ${PROJECT_SOURCE_DIR}/studies/scenes/small_free_flowing.toml ${CMAKE_BINARY_DIR}/restart_test)
set_tests_properties(hopper.restart_bit_identical PROPERTIES LABELS hopper TIMEOUT 300)
# The same for the plane-flow slot hopper: periodic boundaries across a kill -9 and a resume.
add_test(NAME hopper.slot_restart_bit_identical
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/restart_test.sh $<TARGET_FILE:silo>
          ${PROJECT_SOURCE_DIR}/studies/scenes/small_slot.toml ${CMAKE_BINARY_DIR}/slot_restart_test)
set_tests_properties(hopper.slot_restart_bit_identical PROPERTIES LABELS hopper TIMEOUT 300)
add_subdirectory(shear_cell)  # the virtual shear tester (hopper/shear_cell*)
add_subdirectory(liggghts)    # LIGGGHTS as the second engine (hopper/liggghts_*)
