# Deterministic mutation fuzzing of the silo program over the shipped inputs (issue 16): a few
# hundred inputs per command in CI (label fuzz); scripts/fuzz runs thousands for release checks.
add_executable(fuzz_inputs fuzz_inputs.cpp)
target_link_libraries(fuzz_inputs PRIVATE silo::core silo::warnings nlohmann_json::nlohmann_json)
set(SILO_FUZZ_COUNT 300 CACHE STRING "mutated inputs per command in the ctest fuzz run")
add_test(NAME fuzz.inputs
  COMMAND fuzz_inputs $<TARGET_FILE:silo> ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/fuzz ${SILO_FUZZ_COUNT} 16)
set_tests_properties(fuzz.inputs PROPERTIES LABELS fuzz TIMEOUT 900)
