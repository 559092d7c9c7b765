# The bad-input corpus (issue #23): every case in cases.cmake becomes one ctest
# test `bad_input.<name>` that runs `waco` on the bad input and requires its
# exit code and a message naming the file, the field or line, and the value
# (docs/testing.md, "Bad inputs"). Needs WACO_CLI and EXPECT from tests/.
#
#   bad_input(<name> <exit-code> <regex> [SETUP <step>...] [ENV <VAR=value>...] CMD <waco arguments...>)
#
# In every argument @IN@ is this folder, @GEN@ the case's own scratch folder
# (emptied before each run; generated inputs go there, see run_case.sh).

set(BAD_INPUT_TIMEOUT_S 60)   # a case that takes longer hangs: `timeout` ends it and the case fails

function(bad_input name exit_code regex)
  cmake_parse_arguments(PARSE_ARGV 3 BI "" "" "SETUP;ENV;CMD")
  if(NOT BI_CMD)
    message(FATAL_ERROR "bad_input(${name}): no CMD")
  endif()
  set(gen ${CMAKE_BINARY_DIR}/test_out/bad_inputs/${name})
  set(args)
  foreach(list SETUP ENV CMD)
    set(expanded)
    foreach(a IN LISTS BI_${list})
      string(REPLACE "@IN@" "${CMAKE_CURRENT_SOURCE_DIR}" a "${a}")
      string(REPLACE "@GEN@" "${gen}" a "${a}")
      list(APPEND expanded "${a}")
    endforeach()
    set(${list}_X ${expanded})
  endforeach()
  set(command ${CMAKE_CURRENT_SOURCE_DIR}/run_case.sh ${gen} ${BAD_INPUT_TIMEOUT_S} ${SETUP_X} -- ${EXPECT} ${exit_code} ${regex})
  if(ENV_X)
    list(APPEND command env ${ENV_X})
  endif()
  add_test(NAME bad_input.${name} COMMAND ${command} ${WACO_CLI} ${CMD_X})
  # ctest's own limit above the case's, so that `timeout` reports the hang first.
  math(EXPR ctest_limit "${BAD_INPUT_TIMEOUT_S} + 30")
  set_tests_properties(bad_input.${name} PROPERTIES TIMEOUT ${ctest_limit} LABELS bad_input)
endfunction()

include(${CMAKE_CURRENT_SOURCE_DIR}/cases.cmake)
