# Command-line errors (an unknown verb, an unknown option): exit 2 with the
# verbs (prm/cli_errors.sh).
add_test(NAME regression.cli_errors
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/prm/cli_errors.sh $<TARGET_FILE:cohflow>)
set_tests_properties(regression.cli_errors PROPERTIES LABELS regression TIMEOUT 60)
