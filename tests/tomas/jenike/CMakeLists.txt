# Jenike chain (tomas/, issue 3): analytic and literature oracles, the ff regression table, input
# validation, and a smoke test of `silo jenike`.
silo_add_test(jenike
  SOURCES
    radial_stress_field_test.cpp
    flow_factor_table_test.cpp
    yield_locus_test.cpp
    shear_test_io_test.cpp
    flow_function_test.cpp
    critical_outlet_test.cpp
  LIBS silo::tomas silo::core)

# CLI smoke tests: the binary must print the JSON keys of the contract and name a bad flag.
if(TARGET silo)
  add_test(NAME jenike_cli_json
    COMMAND silo jenike ${PROJECT_SOURCE_DIR}/tests/data/jenike/limestone.toml
            --half-angle 20 --json)
  set_tests_properties(jenike_cli_json PROPERTIES LABELS "jenike"
    PASS_REGULAR_EXPRESSION "\"b_min\": 0\\.[0-9]+.*\"flow_factor\": 1\\.[0-9]+.*\"mass_flow_limit_deg\": 2[0-9]\\..*\"sigma_c_crit\": [0-9].*\"verdict\": \"ok\"")
  add_test(NAME jenike_cli_rhodes
    COMMAND silo jenike --flow-function ${PROJECT_SOURCE_DIR}/tests/data/jenike/rhodes_flow_function.csv
            --flow-factor 1.8 --bulk-density 1300 --phi-e 30 --phi-x 19 --half-angle 27.5
            --flow-function-model linear --json)
  set_tests_properties(jenike_cli_rhodes PROPERTIES LABELS "jenike"
    PASS_REGULAR_EXPRESSION "\"b_min\": 0\\.15[5-9]")
  # Angles only (issue 15, point 7): ff and the mass-flow limit, b_min null (it needs a flow function).
  # Rhodes' worked example reads ff ~ 1.8 from the chart for these angles.
  add_test(NAME jenike_cli_angles_only
    COMMAND silo jenike --phi-e 30 --phi-x 19 --half-angle 27.5 --json)
  set_tests_properties(jenike_cli_angles_only PROPERTIES LABELS "jenike"
    PASS_REGULAR_EXPRESSION "\"b_min\": null.*\"flow_factor\": 1\\.8[0-9]+.*\"mass_flow_limit_deg\": 30\\.1.*\"verdict\": \"needs flow function\"")
  add_test(NAME jenike_cli_bad_flag
    COMMAND silo jenike --flow-function ${PROJECT_SOURCE_DIR}/tests/data/jenike/rhodes_flow_function.csv
            --bulk-density -5 --phi-e 30 --phi-x 19 --half-angle 27.5)
  set_tests_properties(jenike_cli_bad_flag PROPERTIES LABELS "jenike"
    PASS_REGULAR_EXPRESSION "--bulk-density' = -5: must be in \\(0, 1e5\\) kg/m\\^3")
endif()
