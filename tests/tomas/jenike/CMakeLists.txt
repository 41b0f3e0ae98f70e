# Jenike chain (tomas/, issue 3): analytic and literature oracles, the ff regression table, input
# validation, and a smoke test of `silo jenike`.
silo_add_test(jenike
  SOURCES
    radial_stress_field_test.cpp
    flow_factor_table_test.cpp
    yield_locus_test.cpp
    shear_test_io_test.cpp
    flow_function_test.cpp
    flowability_test.cpp
    critical_outlet_test.cpp
  LIBS silo::tomas silo::core)

# CLI smoke tests: the binary must print the JSON keys of the contract and name a bad flag. Each
# checks the exit status too (silo_cli_test, tests/CMakeLists.txt: a pass regex alone ignores it).
if(TARGET silo)
  silo_cli_test(jenike_cli_json LABELS jenike
    REGEX "\"b_min\": 0\\.[0-9]+.*\"flow_factor\": 1\\.[0-9]+.*\"mass_flow_limit_deg\": 2[0-9]\\..*\"sigma_c_crit\": [0-9].*\"verdict\": \"ok\""
    COMMAND $<TARGET_FILE:silo> jenike ${PROJECT_SOURCE_DIR}/tests/data/jenike/limestone.toml
            --half-angle 20 --json)
  silo_cli_test(jenike_cli_rhodes LABELS jenike REGEX "\"b_min\": 0\\.15[5-9]"
    COMMAND $<TARGET_FILE:silo> jenike --flow-function ${PROJECT_SOURCE_DIR}/tests/data/jenike/rhodes_flow_function.csv
            --flow-factor 1.8 --bulk-density 1300 --phi-e 30 --phi-x 19 --half-angle 27.5
            --flow-function-model linear --json)
  # Angles only (issue 15, point 7): ff and the mass-flow limit, b_min null (it needs a flow function).
  # Rhodes' worked example reads ff ~ 1.8 from the chart for these angles.
  silo_cli_test(jenike_cli_angles_only LABELS jenike
    REGEX "\"b_min\": null.*\"flow_factor\": 1\\.8[0-9]+.*\"mass_flow_limit_deg\": 30\\.1.*\"verdict\": \"needs flow function\""
    COMMAND $<TARGET_FILE:silo> jenike --phi-e 30 --phi-x 19 --half-angle 27.5 --json)
  silo_cli_test(jenike_cli_bad_flag LABELS jenike RC 2
    REGEX "--bulk-density' = -5: must be in \\(0, 1e5\\) kg/m\\^3"
    COMMAND $<TARGET_FILE:silo> jenike --flow-function ${PROJECT_SOURCE_DIR}/tests/data/jenike/rhodes_flow_function.csv
            --bulk-density -5 --phi-e 30 --phi-x 19 --half-angle 27.5)
endif()
