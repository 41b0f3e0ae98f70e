# The LIGGGHTS engine (issue 13). test_liggghts: the deck (golden text), the dump reader (a
# fixture read back exactly) and the import of synthetic frames, all without LIGGGHTS.
# test_liggghts_e2e: both engines end to end; it FAILS when liggghts or mpirun is missing (CI
# installs them: .ci/run -> scripts/setup), it never skips. Label liggghts_e2e.
silo_add_test(liggghts SOURCES liggghts_export_test.cpp liggghts_import_test.cpp
  LIBS silo::studies silo::hopper silo::analysis silo::core)
silo_add_test(liggghts_e2e SOURCES engine_end_to_end_test.cpp LIBS silo::hopper silo::tomas silo::core)
