# Project-wide helpers: one warnings target and one way to add a test (as Ceres' ceres_test).

add_library(silo_warnings INTERFACE)
add_library(silo::warnings ALIAS silo_warnings)
target_compile_options(silo_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion>)
# CI builds warning-free: every warning of the set above is an error there (SILO_STRICT=1 scripts/test).
option(SILO_WERROR "Treat the project's warnings as errors" OFF)
if(SILO_WERROR)
  target_compile_options(silo_warnings INTERFACE $<$<CXX_COMPILER_ID:GNU,Clang>:-Werror>)
endif()

# silo_add_test(NAME SOURCES a.cpp b.cpp LIBS silo::tomas [LABELS fast])
# Builds build/bin/test_NAME from tests and registers each GoogleTest case with ctest.
function(silo_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(test_${name} ${ARG_SOURCES})
  target_link_libraries(test_${name} PRIVATE ${ARG_LIBS} silo::warnings GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_${name} PRIVATE
    SILO_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SILO_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  include(GoogleTest)
  gtest_discover_tests(test_${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "${name};${ARG_LABELS}")
endfunction()

# silo_add_benchmark(NAME SOURCES a.cpp LIBS silo::tomas)
function(silo_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(bench_${name} ${ARG_SOURCES})
  target_link_libraries(bench_${name} PRIVATE ${ARG_LIBS} silo::warnings benchmark::benchmark)
endfunction()
