# Smoke tests of the silo program as a user runs it: exit status and the interface keys.
set(SILO $<TARGET_FILE:silo>)
add_test(NAME cli.help COMMAND ${SILO} --help)
set_tests_properties(cli.help PROPERTIES PASS_REGULAR_EXPRESSION "tomas")
add_test(NAME cli.tomas_help COMMAND ${SILO} tomas --help)
set_tests_properties(cli.tomas_help PROPERTIES PASS_REGULAR_EXPRESSION "--outlet-width.*\\[m\\]")
add_test(NAME cli.tomas_json COMMAND ${SILO} tomas --json --half-angle 10 --outlet-width 0.02
  --csv ${CMAKE_BINARY_DIR}/cli_test/tomas.csv)
set_tests_properties(cli.tomas_json PROPERTIES PASS_REGULAR_EXPRESSION
  "\"b_min_over_b\".*\"drag_rate_K\".*\"mass_flow\".*\"t76\": 0.0529.*\"v_st\": 0.443")
add_test(NAME cli.tomas_kaskas COMMAND ${SILO} tomas --drag kaskas --json)
set_tests_properties(cli.tomas_kaskas PROPERTIES PASS_REGULAR_EXPRESSION "\"closed_form\": false")
add_test(NAME cli.tomas_arching COMMAND ${SILO} tomas --b-min 0.03)
set_tests_properties(cli.tomas_arching PROPERTIES PASS_REGULAR_EXPRESSION "no discharge")
add_test(NAME cli.tomas_bad_value COMMAND ${SILO} tomas --porosity 1.3)
set_tests_properties(cli.tomas_bad_value PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli.tomas_bad_value_message COMMAND sh -c "${SILO} tomas --porosity 1.3 2>&1; true")
set_tests_properties(cli.tomas_bad_value_message PROPERTIES PASS_REGULAR_EXPRESSION
  "--porosity' = 1.3: must be in \\(0, 1\\)")
add_test(NAME cli.tomas_unknown_key COMMAND sh -c
  "printf 'outlet_width = 0.02\\nporosty = 0.4\\n' > ${CMAKE_BINARY_DIR}/cli_test_bad.toml; ${SILO} tomas ${CMAKE_BINARY_DIR}/cli_test_bad.toml 2>&1; true")
set_tests_properties(cli.tomas_unknown_key PROPERTIES PASS_REGULAR_EXPRESSION
  "cli_test_bad.toml:2: key 'porosty'.*unknown key")

set(CURVE ${PROJECT_SOURCE_DIR}/tests/data/calibration/synthetic_t76_0.06_bmin_0.002.csv)
add_test(NAME cli.calibrate_tomas_json COMMAND ${SILO} calibrate tomas ${CURVE} --json
  --csv ${CMAKE_BINARY_DIR}/cli_test/fit.csv)
# Keys of the issue's interface, and t76 within its 2-sigma band of the generating 0.06 s.
set_tests_properties(cli.calibrate_tomas_json PROPERTIES PASS_REGULAR_EXPRESSION
  "\"b_min\".*\"b_min_stderr\".*\"r2\".*\"rms\".*\"t76\": 0.0599.*\"t76_predicted\".*\"t76_stderr\"")
add_test(NAME cli.calibrate_bad_fit_list COMMAND sh -c "${SILO} calibrate tomas ${CURVE} --fit t77 2>&1; true")
set_tests_properties(cli.calibrate_bad_fit_list PROPERTIES PASS_REGULAR_EXPRESSION "--fit' = t77")
add_test(NAME cli.calibrate_missing_column COMMAND sh -c
  "${SILO} calibrate tomas ${CURVE} --velocity-column v 2>&1; true")
set_tests_properties(cli.calibrate_missing_column PROPERTIES PASS_REGULAR_EXPRESSION
  "no such column; the file has: t, v_outlet")

# silo dem bench --prefetch: the JSON says whether the pair loop prefetched, and prefetching
# changes no bit of the result (the same energy with on and off, 17 digits).
if(TARGET silo::dem)
  add_test(NAME cli.dem_bench_prefetch COMMAND sh -c
    "a=$(${SILO} dem bench --particles 600 --steps 20 --prefetch on --json) && b=$(${SILO} dem bench --particles 600 --steps 20 --prefetch off --json) && echo \"$a\" | grep -q '\"prefetch\": true' && echo \"$b\" | grep -q '\"prefetch\": false' && ea=$(echo \"$a\" | grep translational_energy) && eb=$(echo \"$b\" | grep translational_energy) && test \"$ea\" = \"$eb\" && echo \"same $ea\"")
  set_tests_properties(cli.dem_bench_prefetch PROPERTIES PASS_REGULAR_EXPRESSION "same .*translational_energy")
  add_test(NAME cli.dem_bench_bad_prefetch COMMAND sh -c "${SILO} dem bench --prefetch maybe 2>&1; true")
  set_tests_properties(cli.dem_bench_bad_prefetch PROPERTIES PASS_REGULAR_EXPRESSION "--prefetch.*maybe")
  # --adapt-threads: off holds two threads on every step; on (600 particles, 900 steps: one
  # thread is faster here) moves steps to one thread. The energies are the same to 17 digits.
  add_test(NAME cli.dem_bench_adapt_threads COMMAND sh -c
    "a=$(${SILO} dem bench --particles 600 --steps 900 --threads 2 --adapt-threads on --json) && b=$(${SILO} dem bench --particles 600 --steps 900 --threads 2 --adapt-threads off --json) && echo \"$a\" | grep -q '\"adapt_threads\": true' && echo \"$b\" | grep -q '\"step_threads\": 2' && echo \"$b\" | grep -q '\"thread_switches\": 0' && ea=$(echo \"$a\" | grep translational_energy) && eb=$(echo \"$b\" | grep translational_energy) && test \"$ea\" = \"$eb\" && echo \"same $ea\"")
  set_tests_properties(cli.dem_bench_adapt_threads PROPERTIES PASS_REGULAR_EXPRESSION "same .*translational_energy")
  add_test(NAME cli.dem_bench_bad_adapt_threads COMMAND sh -c "${SILO} dem bench --adapt-threads maybe 2>&1; true")
  set_tests_properties(cli.dem_bench_bad_adapt_threads PROPERTIES PASS_REGULAR_EXPRESSION "--adapt-threads.*maybe")
endif()

get_property(cli_tests DIRECTORY PROPERTY TESTS)
set_tests_properties(${cli_tests} PROPERTIES LABELS cli)

if(TARGET silo::hopper)
  add_test(NAME cli.calibrate_cohesion_bad_study COMMAND sh -c
    "printf 'scene = \"nowhere.toml\"\\n' > ${CMAKE_BINARY_DIR}/cli_bad_study.toml; ${SILO} calibrate cohesion ${CMAKE_BINARY_DIR}/cli_bad_study.toml --target ${CURVE} 2>&1; true")
  set_tests_properties(cli.calibrate_cohesion_bad_study PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION
    "cli_bad_study.toml:1: key 'scene' = \"nowhere.toml\": no such file")
  set(SMALL_SCENE ${PROJECT_SOURCE_DIR}/studies/scenes/small_free_flowing.toml)
  add_test(NAME cli.calibrate_cohesion_budget_below_replicates COMMAND sh -c
    "printf 'scene = \"${SMALL_SCENE}\"\\nreplicates = 3\\nmax_runs = 6\\n' > ${CMAKE_BINARY_DIR}/cli_budget.toml; ${SILO} calibrate cohesion ${CMAKE_BINARY_DIR}/cli_budget.toml --target ${CURVE} 2>&1; true")
  set_tests_properties(cli.calibrate_cohesion_budget_below_replicates PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION
    "cli_budget.toml:3: key 'max_runs' = 6: must allow \\(surrogate_points \\+ 1\\) x replicates = 15 DEM runs")
  add_test(NAME cli.calibrate_cohesion_unknown_quantity COMMAND sh -c
    "printf 'scene = \"${SMALL_SCENE}\"\\nmatch = \"t76,kappa\"\\n' > ${CMAKE_BINARY_DIR}/cli_match.toml; ${SILO} calibrate cohesion ${CMAKE_BINARY_DIR}/cli_match.toml --target ${CURVE} 2>&1; true")
  set_tests_properties(cli.calibrate_cohesion_unknown_quantity PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION
    "cli_match.toml:2: key 'match'.*unknown quantity 'kappa'")
  # A velocity-only curve cannot give the bulk discharge rate: the missing column is named before any DEM run.
  add_test(NAME cli.calibrate_cohesion_bulk_needs_discharged_mass COMMAND sh -c
    "printf 'scene = \"${SMALL_SCENE}\"\\nmatch = \"mass_flow_bulk\"\\n' > ${CMAKE_BINARY_DIR}/cli_bulk.toml; ${SILO} calibrate cohesion ${CMAKE_BINARY_DIR}/cli_bulk.toml --target ${CURVE} --out ${CMAKE_BINARY_DIR}/cli_bulk_out 2>&1; test ! -d ${CMAKE_BINARY_DIR}/cli_bulk_out/runs")
  set_tests_properties(cli.calibrate_cohesion_bulk_needs_discharged_mass PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION
    "discharged_mass.*no such column; the file has: t, v_outlet")
  add_test(NAME cli.calibrate_cohesion_needs_a_target COMMAND sh -c
    "printf 'scene = \"${SMALL_SCENE}\"\\n' > ${CMAKE_BINARY_DIR}/cli_notarget.toml; ${SILO} calibrate cohesion ${CMAKE_BINARY_DIR}/cli_notarget.toml 2>&1; true")
  set_tests_properties(cli.calibrate_cohesion_needs_a_target PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION
    "give --target CURVE.csv \\(repeatable\\), --target-mass-flow or --target-b-min")
  add_test(NAME hopper.calibrate_cohesion_end_to_end
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/calibrate_cohesion_end_to_end.sh ${SILO} ${PROJECT_SOURCE_DIR}
            ${CMAKE_BINARY_DIR}/calibrate_cohesion_e2e)
  set_tests_properties(hopper.calibrate_cohesion_end_to_end PROPERTIES LABELS hopper TIMEOUT 300)
  add_test(NAME cli.study_bad_case COMMAND sh -c
    "printf 'scene = \"${PROJECT_SOURCE_DIR}/studies/scenes/small_free_flowing.toml\"\n[[case]]\nname = \"a\"\nkohesion = 1\n' > ${CMAKE_BINARY_DIR}/cli_bad_study2.toml; ${SILO} study ${CMAKE_BINARY_DIR}/cli_bad_study2.toml 2>&1; true")
  set_tests_properties(cli.study_bad_case PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION
    "cli_bad_study2.toml:4: key 'case\\[0\\].kohesion' = 1: unknown key")
  add_test(NAME cli.report_not_a_run COMMAND sh -c "${SILO} report ${CMAKE_BINARY_DIR} 2>&1; true")
  set_tests_properties(cli.report_not_a_run PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION "summary.json")
  add_test(NAME cli.dem_run_bad_scene COMMAND sh -c
    "sed 's/half_angle = 20.0/half_angle = -20.0/' ${PROJECT_SOURCE_DIR}/studies/scenes/small_free_flowing.toml > ${CMAKE_BINARY_DIR}/cli_bad_scene.toml; ${SILO} dem run ${CMAKE_BINARY_DIR}/cli_bad_scene.toml 2>&1; true")
  set_tests_properties(cli.dem_run_bad_scene PROPERTIES LABELS cli PASS_REGULAR_EXPRESSION
    "cli_bad_scene.toml:9: key 'hopper.half_angle' = -20.0: must be in \\(0, 90\\) degrees")
endif()
# silo study --resume refuses a folder that holds no study (issue 15 point 7: it used to do nothing).
add_test(NAME cli.study_resume_nothing COMMAND sh -c
  "${SILO} study ${PROJECT_SOURCE_DIR}/studies/paper.toml --out ${CMAKE_BINARY_DIR}/cli_test/no_such_study --resume 2>&1; true")
set_tests_properties(cli.study_resume_nothing PROPERTIES PASS_REGULAR_EXPRESSION
  "'--resume' = .*no_such_study: no study to resume in this folder")
# Replicate outlet reductions (issue 33): the options that do not go with them are refused with
# the file, line and key, and the exit status is checked too ("rc=" after the message: a pass
# regex alone would ignore it).
add_test(NAME cli.study_seeds_refuse_seed_from_previous COMMAND sh -c
  "printf 'scene = \"${PROJECT_SOURCE_DIR}/studies/scenes/small_free_flowing.toml\"\n[[case]]\nname = \"a\"\n[bmin]\ncases = [\"a\"]\nfill_height_factor = 2.0\nseeds = 2\nseed_from_previous = true\n' > ${CMAKE_BINARY_DIR}/cli_seeds_study.toml; ${SILO} study ${CMAKE_BINARY_DIR}/cli_seeds_study.toml --out ${CMAKE_BINARY_DIR}/cli_test/seeds 2>&1; echo rc=$?")
set_tests_properties(cli.study_seeds_refuse_seed_from_previous PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "cli_seeds_study.toml:8: key 'bmin.seed_from_previous' = true: not with seeds.*rc=[1-9]")
add_test(NAME cli.study_seeds_need_a_short_fill COMMAND sh -c
  "printf 'scene = \"${PROJECT_SOURCE_DIR}/studies/scenes/small_free_flowing.toml\"\n[[case]]\nname = \"a\"\n[bmin]\ncases = [\"a\"]\nseeds = 2\n' > ${CMAKE_BINARY_DIR}/cli_seeds_study2.toml; ${SILO} study ${CMAKE_BINARY_DIR}/cli_seeds_study2.toml --out ${CMAKE_BINARY_DIR}/cli_test/seeds2 2>&1; echo rc=$?")
set_tests_properties(cli.study_seeds_need_a_short_fill PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "cli_seeds_study2.toml:6: key 'bmin.seeds' = 2: replicate fills need a short fill.*rc=[1-9]")
add_test(NAME cli.study_skip_unknown_group COMMAND sh -c
  "${SILO} study ${PROJECT_SOURCE_DIR}/studies/paper.toml --skip-group nope --out ${CMAKE_BINARY_DIR}/cli_test/skip 2>&1; echo rc=$?")
set_tests_properties(cli.study_skip_unknown_group PROPERTIES LABELS cli
  PASS_REGULAR_EXPRESSION "'--skip-group' = nope: no case has this group.*rc=[1-9]")
