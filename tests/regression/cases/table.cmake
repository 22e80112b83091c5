# `cohflow table export --law`: the named law at each point's measured (I, eta)
# (prm/table_law.cmake says what is checked).
add_test(NAME regression.table_law
  COMMAND ${CMAKE_COMMAND} -DCOHFLOW=$<TARGET_FILE:cohflow>
          -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DNUMDIFF=${NUMDIFF}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/table_law
          -DEXPECTED_DIR=${CMAKE_CURRENT_SOURCE_DIR}/expected/table_law
          -P ${CMAKE_CURRENT_SOURCE_DIR}/prm/table_law.cmake)
set_tests_properties(regression.table_law PROPERTIES LABELS regression TIMEOUT 120)
