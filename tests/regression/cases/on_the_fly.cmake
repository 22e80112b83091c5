# On-the-fly calibration: the tiny DEM case gives the same cells, table and
# profile on 1 and on 2 ranks (the continuum distributed, the cells farmed
# out over the ranks; tests/regression/prm/on_the_fly_ranks.sh).
add_test(NAME regression.flow_on_the_fly_ranks
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/prm/on_the_fly_ranks.sh
          $<TARGET_FILE:cohflow>
          ${CMAKE_CURRENT_SOURCE_DIR}/prm/flow_on_the_fly_tiny.prm
          ${CMAKE_CURRENT_BINARY_DIR}/flow_on_the_fly_ranks ${NUMDIFF}
          "${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe")
set_tests_properties(regression.flow_on_the_fly_ranks PROPERTIES
  LABELS "regression;mpi" PROCESSORS 2 TIMEOUT 300)
# A new table that cannot be written stops every rank, the reason said
# once (the first line of stderr, and the next is not cohflow's: mpirun's
# own report follows).
cohflow_regression(flow_on_the_fly_unwritable VERB flow RANKS 2 LABELS mpi
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/flow_on_the_fly_unwritable.prm
  EXPECT_FAILURE "^cohflow flow: on the fly: cannot create 'no/such/directory/table.h5': No such file or directory\n([^c]|$)")
