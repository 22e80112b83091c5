# `cohflow table export --law`: the named law at each point's measured (I, eta)
# (prm/table_law.cmake says what is checked).
add_test(NAME regression.table_law
  COMMAND ${CMAKE_COMMAND} -DCOHFLOW=$<TARGET_FILE:cohflow>
          -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DNUMDIFF=${NUMDIFF}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/table_law
          -DEXPECTED_DIR=${CMAKE_CURRENT_SOURCE_DIR}/expected/table_law
          -P ${CMAKE_CURRENT_SOURCE_DIR}/prm/table_law.cmake)
set_tests_properties(regression.table_law PROPERTIES LABELS regression TIMEOUT 120)
# `cohflow table plot`: a table with NaN quantities (the closed-form one) is
# plotted with what it has, a failed or short write leaves no picture
# (prm/table_plot.sh says what is checked).
cohflow_script_test(table_plot table_plot.sh 300)
# `cohflow table upgrade`: the earliest HDF5 format (no metadata checksums)
# is refused by the other verbs and upgraded by this one
# (prm/table_upgrade.sh says what is checked).
cohflow_script_test(table_upgrade table_upgrade.sh 120)
