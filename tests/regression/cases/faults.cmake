# Failed writes (a full disk), injected into each kind of writer on one
# rank or all: every run stops on every rank with the reason, a campaign
# cell that could not write is retried on --resume (write_faults.sh).
if(COHFLOW_DEM_EXPECTED)
  set(write_faults_expected ${COHFLOW_DEM_EXPECTED}/calibrate_tiny/table.csv)
endif()
add_test(NAME regression.write_faults
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/prm/write_faults.sh
          $<TARGET_FILE:cohflow>
          ${CMAKE_CURRENT_SOURCE_DIR}/prm/flow_plane_periodic.prm
          ${CMAKE_CURRENT_SOURCE_DIR}/prm/calibrate_tiny.prm
          ${CMAKE_CURRENT_BINARY_DIR}/write_faults ${NUMDIFF}
          "${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe"
          ${write_faults_expected})
set_tests_properties(regression.write_faults PROPERTIES
  LABELS "regression;mpi" PROCESSORS 2 TIMEOUT 900)
