# GoogleTest suites, one folder per module (a module's sub-suites in sub-folders: tomas/jenike,
# hopper/shear_cell, hopper/liggghts). Each test binary is build/bin/test_<name>.
# silo_cli_test(<name> [RC <n>|nonzero] [REGEX <ere>...] [ABSENT <ere>...] [AFTER <sh>...]
#               [LABELS <l>...] COMMAND <cmd> [args...])
# A CLI test that checks the exit status (default 0) and the output together, through
# cli/check_cli.sh: ctest's PASS_REGULAR_EXPRESSION ignores the exit status, so a command that
# printed the right text and then exited non-zero used to pass. Regexes are grep -E over the
# output with newlines turned into spaces (".*" spans lines, as in a ctest pass regex).
set(SILO_CHECK_CLI ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_cli.sh)
function(silo_cli_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "RC" "REGEX;ABSENT;AFTER;LABELS;COMMAND")
  if(NOT DEFINED arg_RC)
    set(arg_RC 0)
  endif()
  set(checks --rc ${arg_RC})
  # A ';' in a regex or a command is escaped, or list(APPEND) would split it in two arguments.
  foreach(kind REGEX ABSENT AFTER)
    string(TOLOWER "--${kind}" flag)
    foreach(value IN LISTS arg_${kind})
      string(REPLACE ";" "\\;" value "${value}")
      list(APPEND checks ${flag} "${value}")
    endforeach()
  endforeach()
  add_test(NAME ${name} COMMAND bash ${SILO_CHECK_CLI} ${checks} -- ${arg_COMMAND})
  if(arg_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${arg_LABELS}")
  endif()
endfunction()

add_subdirectory(core)
add_subdirectory(tomas)
add_subdirectory(cli)
add_subdirectory(calibration)
add_subdirectory(analysis)
if(TARGET silo::dem AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dem/CMakeLists.txt)
  add_subdirectory(dem)
endif()
if(TARGET silo::hopper)
  add_subdirectory(hopper)
  add_subdirectory(studies)
  add_subdirectory(reports)
  add_subdirectory(fuzz)
endif()
