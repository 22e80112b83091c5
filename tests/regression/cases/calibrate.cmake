# `cohflow calibrate` on the tiny campaign (real DEM): the table's CSV
# export against the expected one. Serial (2 threads) and on 2 MPI ranks
# (task farm) must give the same table: both compare with the same
# expected file (calibrate_tiny_mpi's is a copy of calibrate_tiny's).
# Cells are bit-reproducible on one build, hence the tight tolerance.
cohflow_regression(calibrate_tiny VERB calibrate
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/calibrate_tiny.prm
  ABS 1e-9 REL 1e-7 DEM)
cohflow_regression(calibrate_tiny_mpi VERB calibrate
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/calibrate_tiny.prm
  RANKS 2 ABS 1e-9 REL 1e-7 DEM)

if(COHFLOW_DEM_EXPECTED)
# Stop after one cell (--max-cells 1), --resume: the same table, and only
# the three missing cells run in the second session.
add_test(NAME regression.calibrate_resume
  COMMAND ${CMAKE_COMMAND} -DCOHFLOW=$<TARGET_FILE:cohflow>
          -DPRM=${CMAKE_CURRENT_SOURCE_DIR}/prm/calibrate_tiny.prm
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/calibrate_resume
          -DNUMDIFF=${NUMDIFF}
          -DEXPECTED=${COHFLOW_DEM_EXPECTED}/calibrate_tiny/table.csv
          -P ${CMAKE_CURRENT_SOURCE_DIR}/prm/calibrate_resume.cmake)
set_tests_properties(regression.calibrate_resume PROPERTIES LABELS regression
  TIMEOUT 600)

# Kill the campaign while a cell is half-run (a checkpoint in cells/),
# --resume: the cell continues from its checkpoint and the table is the
# uninterrupted one.
add_test(NAME regression.calibrate_kill_mid_cell
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/prm/calibrate_kill_mid_cell.sh
          $<TARGET_FILE:cohflow> ${CMAKE_CURRENT_SOURCE_DIR}/prm/calibrate_tiny.prm
          ${CMAKE_CURRENT_BINARY_DIR}/calibrate_kill_mid_cell ${NUMDIFF}
          ${COHFLOW_DEM_EXPECTED}/calibrate_tiny/table.csv)
set_tests_properties(regression.calibrate_kill_mid_cell PROPERTIES
  LABELS regression TIMEOUT 600)

# SIGTERM stops the campaign: no more cells handed out, the running ones
# checkpointed at a record boundary and not recorded (exit 143, how to
# continue); a second campaign in its directory is refused (also on 2
# ranks); the resume gives the uninterrupted table and, once finished,
# --resume does nothing.
add_test(NAME regression.calibrate_signal
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/prm/calibrate_signal.sh
          $<TARGET_FILE:cohflow> ${CMAKE_CURRENT_SOURCE_DIR}/prm/calibrate_tiny.prm
          ${CMAKE_CURRENT_BINARY_DIR}/calibrate_signal ${NUMDIFF}
          ${COHFLOW_DEM_EXPECTED}/calibrate_tiny/table.csv
          "${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe")
set_tests_properties(regression.calibrate_signal PROPERTIES
  LABELS "regression;mpi" PROCESSORS 2 TIMEOUT 600)
endif()

# A bad grid is refused before any work, naming file, line and parameter;
# a damaged table is refused by `cohflow table`.
cohflow_regression(calibrate_bad_grid VERB calibrate
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/calibrate_bad_grid.prm
  EXPECT_ERROR "calibrate_bad_grid.prm:3: parameter 'Campaign/Adhesion indices'.*strictly increasing")
# A shear file given to calibrate ran the default 30-cell grid; a grid
# without eta = 0 ran every cell before its fit failed. Both refused.
cohflow_regression(calibrate_shear_file VERB calibrate
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/shear_tiny.prm
  EXPECT_ERROR "shear_tiny.prm:12: parameter 'Loading/Inertial number': Loading/Inertial number = 0.2 is a `cohflow shear` parameter that calibrate does not use")
cohflow_regression(calibrate_without_eta0 VERB calibrate
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/calibrate_without_eta0.prm
  EXPECT_ERROR "calibrate_without_eta0.prm:5: parameter 'Campaign/Adhesion indices': the grid has no eta = 0")
add_test(NAME regression.calibrate_table_refusal
  COMMAND ${CMAKE_COMMAND} -DCOHFLOW=$<TARGET_FILE:cohflow>
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/calibrate_table_refusal
          -P ${CMAKE_CURRENT_SOURCE_DIR}/prm/calibrate_table_refusal.cmake)
set_tests_properties(regression.calibrate_table_refusal PROPERTIES
  LABELS regression TIMEOUT 60)

# `cohflow table fit` on the closed-form table (the paper's law at grid
# points, no noise): the mu(I) fit must return the paper's coefficients to
# the printed digits.
add_test(NAME regression.table_fit_closed_form
  COMMAND $<TARGET_FILE:cohflow> table fit
          ${PROJECT_SOURCE_DIR}/data/rheology/closed_form_paper.h5
          --output ${CMAKE_CURRENT_BINARY_DIR}/table_fit_closed_form.h5 --force)
set_tests_properties(regression.table_fit_closed_form PROPERTIES
  LABELS regression TIMEOUT 60
  PASS_REGULAR_EXPRESSION "mu1 = 0.29 [+]- [^\n]*\n *mu2 = 0.8 [+]- [^\n]*\n *I0 = 0.19 [+]-")
