# Smoke tests of the silo program as a user runs it: exit status and the interface keys.
# Each test checks the exit status and the output together (silo_cli_test, tests/CMakeLists.txt):
# a pass regex alone would let a command that printed the right text and then failed pass.
# Exit statuses (studies/cli/main.cpp): 0 success, 2 an input error (InputError or
# InvalidParameters: the file, line, key and rule are named), 1 any other error.
set(SILO $<TARGET_FILE:silo>)
set(OUT ${CMAKE_BINARY_DIR}/cli_test)
file(MAKE_DIRECTORY ${OUT})
silo_cli_test(cli.help REGEX "tomas" COMMAND ${SILO} --help)
silo_cli_test(cli.tomas_help REGEX "--outlet-width.*\\[m\\]" COMMAND ${SILO} tomas --help)
silo_cli_test(cli.tomas_json
  REGEX "\"b_min_over_b\".*\"drag_rate_K\".*\"mass_flow\".*\"t76\": 0.0529.*\"v_st\": 0.443"
  COMMAND ${SILO} tomas --json --half-angle 10 --outlet-width 0.02 --csv ${OUT}/tomas.csv)
silo_cli_test(cli.tomas_kaskas REGEX "\"closed_form\": false" COMMAND ${SILO} tomas --drag kaskas --json)
# An outlet below b_min gives no discharge: a result, not an error, so the status is 0.
silo_cli_test(cli.tomas_arching REGEX "no discharge" COMMAND ${SILO} tomas --b-min 0.03)
silo_cli_test(cli.tomas_bad_value RC 2 REGEX "--porosity' = 1.3: must be in \\(0, 1\\)"
  COMMAND ${SILO} tomas --porosity 1.3)
silo_cli_test(cli.tomas_unknown_key RC 2 REGEX "cli_test_bad.toml:2: key 'porosty'.*unknown key"
  COMMAND sh -c "printf 'outlet_width = 0.02\\nporosty = 0.4\\n' > ${CMAKE_BINARY_DIR}/cli_test_bad.toml && exec ${SILO} tomas ${CMAKE_BINARY_DIR}/cli_test_bad.toml")

set(CURVE ${PROJECT_SOURCE_DIR}/tests/data/calibration/synthetic_t76_0.06_bmin_0.002.csv)
# Keys of the issue's interface, and t76 within its 2-sigma band of the generating 0.06 s.
silo_cli_test(cli.calibrate_tomas_json
  REGEX "\"b_min\".*\"b_min_stderr\".*\"r2\".*\"rms\".*\"t76\": 0.0599.*\"t76_predicted\".*\"t76_stderr\""
  COMMAND ${SILO} calibrate tomas ${CURVE} --json --csv ${OUT}/fit.csv)
silo_cli_test(cli.calibrate_bad_fit_list RC 2 REGEX "--fit' = t77"
  COMMAND ${SILO} calibrate tomas ${CURVE} --fit t77)
silo_cli_test(cli.calibrate_missing_column RC 2 REGEX "no such column; the file has: t, v_outlet"
  COMMAND ${SILO} calibrate tomas ${CURVE} --velocity-column v)

# silo dem bench --prefetch: the JSON says whether the pair loop prefetched, and prefetching
# changes no bit of the result (the same energy with on and off, 17 digits).
if(TARGET silo::dem)
  silo_cli_test(cli.dem_bench_prefetch REGEX "same .*translational_energy" COMMAND sh -c
    "a=$(${SILO} dem bench --particles 600 --steps 20 --prefetch on --json) && b=$(${SILO} dem bench --particles 600 --steps 20 --prefetch off --json) && echo \"$a\" | grep -q '\"prefetch\": true' && echo \"$b\" | grep -q '\"prefetch\": false' && ea=$(echo \"$a\" | grep translational_energy) && eb=$(echo \"$b\" | grep translational_energy) && test \"$ea\" = \"$eb\" && echo \"same $ea\"")
  silo_cli_test(cli.dem_bench_bad_prefetch RC nonzero REGEX "--prefetch.*maybe"
    COMMAND ${SILO} dem bench --prefetch maybe)
  # --adapt-threads: off holds two threads on every step; on (600 particles, 900 steps: one
  # thread is faster here) moves steps to one thread: at least one switch, and some steps on
  # one thread. The energies are the same to 17 digits.
  silo_cli_test(cli.dem_bench_adapt_threads REGEX "same .*translational_energy" COMMAND sh -c
    "a=$(${SILO} dem bench --particles 600 --steps 900 --threads 2 --adapt-threads on --json) && b=$(${SILO} dem bench --particles 600 --steps 900 --threads 2 --adapt-threads off --json) && echo \"$a\" | grep -q '\"adapt_threads\": true' && echo \"$a\" | grep -Eq '\"thread_switches\": [1-9]' && echo \"$b\" | grep -q '\"step_threads\": 2' && echo \"$b\" | grep -q '\"thread_switches\": 0' && ea=$(echo \"$a\" | grep translational_energy) && eb=$(echo \"$b\" | grep translational_energy) && test \"$ea\" = \"$eb\" && echo \"same $ea\"")
  silo_cli_test(cli.dem_bench_bad_adapt_threads RC nonzero REGEX "--adapt-threads.*maybe"
    COMMAND ${SILO} dem bench --adapt-threads maybe)
endif()

if(TARGET silo::hopper)
  silo_cli_test(cli.calibrate_cohesion_bad_study RC 2
    REGEX "cli_bad_study.toml:1: key 'scene' = \"nowhere.toml\": no such file"
    COMMAND sh -c "printf 'scene = \"nowhere.toml\"\\n' > ${CMAKE_BINARY_DIR}/cli_bad_study.toml && exec ${SILO} calibrate cohesion ${CMAKE_BINARY_DIR}/cli_bad_study.toml --target ${CURVE}")
  set(SMALL_SCENE ${PROJECT_SOURCE_DIR}/studies/scenes/small_free_flowing.toml)
  silo_cli_test(cli.calibrate_cohesion_budget_below_replicates RC 2
    REGEX "cli_budget.toml:3: key 'max_runs' = 6: must allow \\(surrogate_points \\+ 1\\) x replicates = 15 DEM runs"
    COMMAND sh -c "printf 'scene = \"${SMALL_SCENE}\"\\nreplicates = 3\\nmax_runs = 6\\n' > ${CMAKE_BINARY_DIR}/cli_budget.toml && exec ${SILO} calibrate cohesion ${CMAKE_BINARY_DIR}/cli_budget.toml --target ${CURVE}")
  silo_cli_test(cli.calibrate_cohesion_unknown_quantity RC 2
    REGEX "cli_match.toml:2: key 'match'.*unknown quantity 'kappa'"
    COMMAND sh -c "printf 'scene = \"${SMALL_SCENE}\"\\nmatch = \"t76,kappa\"\\n' > ${CMAKE_BINARY_DIR}/cli_match.toml && exec ${SILO} calibrate cohesion ${CMAKE_BINARY_DIR}/cli_match.toml --target ${CURVE}")
  # Issue 38: match = "" started a calibration with nothing to match; a repeated quantity too.
  silo_cli_test(cli.calibrate_cohesion_empty_match RC 2
    REGEX "cli_match_empty.toml: key 'match' = \"\": names no quantity"
    COMMAND sh -c "printf 'scene = \"${SMALL_SCENE}\"\\nmatch = \"\"\\n' > ${CMAKE_BINARY_DIR}/cli_match_empty.toml && exec ${SILO} calibrate cohesion ${CMAKE_BINARY_DIR}/cli_match_empty.toml --target ${CURVE}")
  silo_cli_test(cli.calibrate_cohesion_repeated_match RC 2
    REGEX "cli_match_twice.toml: key 'match' = t76: is listed twice"
    COMMAND sh -c "printf 'scene = \"${SMALL_SCENE}\"\\nmatch = \"t76,t76\"\\n' > ${CMAKE_BINARY_DIR}/cli_match_twice.toml && exec ${SILO} calibrate cohesion ${CMAKE_BINARY_DIR}/cli_match_twice.toml --target ${CURVE}")
  # A velocity-only curve cannot give the bulk discharge rate: the missing column is named before
  # any DEM run (no runs/ folder is written; the folder is removed first so that a stale one from
  # an earlier run cannot hide a regression or fail the test wrongly).
  silo_cli_test(cli.calibrate_cohesion_bulk_needs_discharged_mass RC 2
    REGEX "discharged_mass.*no such column; the file has: t, v_outlet"
    AFTER "test ! -d ${CMAKE_BINARY_DIR}/cli_bulk_out/runs"
    COMMAND sh -c "rm -rf ${CMAKE_BINARY_DIR}/cli_bulk_out && printf 'scene = \"${SMALL_SCENE}\"\\nmatch = \"mass_flow_bulk\"\\n' > ${CMAKE_BINARY_DIR}/cli_bulk.toml && exec ${SILO} calibrate cohesion ${CMAKE_BINARY_DIR}/cli_bulk.toml --target ${CURVE} --out ${CMAKE_BINARY_DIR}/cli_bulk_out")
  silo_cli_test(cli.calibrate_cohesion_needs_a_target RC 2
    REGEX "give --target CURVE.csv \\(repeatable\\), --target-mass-flow or --target-b-min"
    COMMAND sh -c "printf 'scene = \"${SMALL_SCENE}\"\\n' > ${CMAKE_BINARY_DIR}/cli_notarget.toml && exec ${SILO} calibrate cohesion ${CMAKE_BINARY_DIR}/cli_notarget.toml")
  add_test(NAME hopper.calibrate_cohesion_end_to_end
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/calibrate_cohesion_end_to_end.sh ${SILO} ${PROJECT_SOURCE_DIR}
            ${CMAKE_BINARY_DIR}/calibrate_cohesion_e2e)
  set_tests_properties(hopper.calibrate_cohesion_end_to_end PROPERTIES LABELS hopper TIMEOUT 300)
  silo_cli_test(cli.study_bad_case RC 2
    REGEX "cli_bad_study2.toml:4: key 'case\\[0\\].kohesion' = 1: unknown key"
    COMMAND sh -c "printf 'scene = \"${SMALL_SCENE}\"\n[[case]]\nname = \"a\"\nkohesion = 1\n' > ${CMAKE_BINARY_DIR}/cli_bad_study2.toml && exec ${SILO} study ${CMAKE_BINARY_DIR}/cli_bad_study2.toml")
  # Not a run folder: a plain error (status 1), not an input error of a file's key.
  silo_cli_test(cli.report_not_a_run RC 1 REGEX "summary.json" COMMAND ${SILO} report ${CMAKE_BINARY_DIR})
  silo_cli_test(cli.dem_run_bad_scene RC 2
    REGEX "cli_bad_scene.toml:9: key 'hopper.half_angle' = -20.0: must be in \\(0, 90\\) degrees"
    COMMAND sh -c "sed 's/half_angle = 20.0/half_angle = -20.0/' ${SMALL_SCENE} > ${CMAKE_BINARY_DIR}/cli_bad_scene.toml && exec ${SILO} dem run ${CMAKE_BINARY_DIR}/cli_bad_scene.toml")
  # Replicate outlet reductions (issue 33): the options that do not go with them are refused with
  # the file, line and key.
  silo_cli_test(cli.study_seeds_refuse_seed_from_previous RC 2
    REGEX "cli_seeds_study.toml:8: key 'bmin.seed_from_previous' = true: not with seeds"
    COMMAND sh -c "printf 'scene = \"${SMALL_SCENE}\"\n[[case]]\nname = \"a\"\n[bmin]\ncases = [\"a\"]\nfill_height_factor = 2.0\nseeds = 2\nseed_from_previous = true\n' > ${CMAKE_BINARY_DIR}/cli_seeds_study.toml && exec ${SILO} study ${CMAKE_BINARY_DIR}/cli_seeds_study.toml --out ${OUT}/seeds")
  silo_cli_test(cli.study_seeds_need_a_short_fill RC 2
    REGEX "cli_seeds_study2.toml:6: key 'bmin.seeds' = 2: replicate fills need a short fill"
    COMMAND sh -c "printf 'scene = \"${SMALL_SCENE}\"\n[[case]]\nname = \"a\"\n[bmin]\ncases = [\"a\"]\nseeds = 2\n' > ${CMAKE_BINARY_DIR}/cli_seeds_study2.toml && exec ${SILO} study ${CMAKE_BINARY_DIR}/cli_seeds_study2.toml --out ${OUT}/seeds2")
endif()
# silo study --resume refuses a folder that holds no study (issue 15 point 7: it used to do nothing).
silo_cli_test(cli.study_resume_nothing RC 2
  REGEX "'--resume' = .*no_such_study: no study to resume in this folder"
  COMMAND ${SILO} study ${PROJECT_SOURCE_DIR}/studies/paper.toml --out ${OUT}/no_such_study --resume)
silo_cli_test(cli.study_skip_unknown_group RC 2
  REGEX "'--skip-group' = nope: no case has this group"
  COMMAND ${SILO} study ${PROJECT_SOURCE_DIR}/studies/paper.toml --skip-group nope --out ${OUT}/skip)

get_property(cli_tests DIRECTORY PROPERTY TESTS)
list(REMOVE_ITEM cli_tests hopper.calibrate_cohesion_end_to_end)
set_tests_properties(${cli_tests} PROPERTIES LABELS cli)
