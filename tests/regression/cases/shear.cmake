# `cohflow shear` on the tiny scene: the JSON summary (steady averages,
# errors, flags, NLGS statistics) against the expected one. The run is
# bit-reproducible on one build (same results twice, and after --resume),
# so the tolerance is tight; a change of the engine or of the measurements
# changes these numbers and the expected file must be renewed on purpose.
cohflow_regression(shear VERB shear
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/shear_tiny.prm
  ABS 1e-9 REL 1e-7 DEM)

# Bad parameter files are refused before any work, naming file, line and
# parameter.
cohflow_regression(shear_bad_typo VERB shear
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/shear_bad_typo.prm
  EXPECT_ERROR "shear_bad_typo.prm.*Line <3>.*Inertial numbr.*Loading")
cohflow_regression(shear_bad_type VERB shear
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/shear_bad_type.prm
  EXPECT_ERROR "Line <3>.*value many.*Number of particles.*Integer range")
cohflow_regression(shear_bad_range VERB shear
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/shear_bad_range.prm
  EXPECT_ERROR "Line <3>.*-0.1.*Inertial number.*Double 1e-05...1")
cohflow_regression(shear_bad_diameters VERB shear
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/shear_bad_diameters.prm
  EXPECT_ERROR "shear_bad_diameters.prm:4: parameter 'Sample/Maximum diameter': d_max = 1 is smaller than d_min = 2")
cohflow_regression(shear_empty VERB shear
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/shear_empty.prm
  EXPECT_ERROR "shear_empty.prm' sets no parameter \\(it is empty or only comments\\): refused rather than running every default; `cohflow shear --print-parameters > ")
# The same in deal.II's JSON format: {} ran every default.
cohflow_regression(shear_empty_json VERB shear
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/shear_empty.json
  EXPECT_ERROR "shear_empty.json' sets no parameter")
cohflow_regression(shear_duplicate_entry VERB shear
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/shear_duplicate_entry.prm
  EXPECT_ERROR "shear_duplicate_entry.prm:5: parameter 'Sample/Seed' is set again \\(first at line 4\\)")
# JSON allows a key twice in one object; deal.II would keep the last.
cohflow_regression(shear_duplicate_entry_json VERB shear
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/shear_duplicate_entry.json
  EXPECT_ERROR "shear_duplicate_entry.json': 'Sample/Seed' is set twice; only the last would count: keep one")
# Values in their Patterns that failed only after work started (issue:
# d_max/d_min = 1e120 ended in the engine's allocation).
cohflow_regression(shear_huge_size_ratio VERB shear
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/shear_huge_size_ratio.prm
  EXPECT_ERROR "shear_huge_size_ratio.prm:6: parameter 'Sample/Maximum diameter': d_max/d_min = 1e\\+120 is above 1000")
cohflow_regression(shear_disk_wider_than_cell VERB shear
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/shear_disk_wider_than_cell.prm
  EXPECT_ERROR "shear_disk_wider_than_cell.prm:7: parameter 'Sample/Maximum diameter': the largest disk .* its own periodic image")
cohflow_regression(shear_bad_exclusion VERB shear
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/shear_bad_exclusion.prm
  EXPECT_ERROR "shear_bad_exclusion.prm:6: parameter 'Measurements/Wall exclusion'.*control volume")

# Interrupt (kill) a run after its first checkpoint, --resume it, and get the
# uninterrupted run's results bit for bit.
add_test(NAME regression.shear_resume
  COMMAND ${CMAKE_COMMAND} -DCOHFLOW=$<TARGET_FILE:cohflow>
          -DPRM=${CMAKE_CURRENT_SOURCE_DIR}/prm/shear_tiny.prm
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/shear_resume
          -P ${CMAKE_CURRENT_SOURCE_DIR}/prm/shear_resume.cmake)
set_tests_properties(regression.shear_resume PROPERTIES LABELS regression)

# SIGTERM stops a run at a record boundary with a checkpoint (exit 143, how
# to continue); a second writer in its directory is refused; --resume continues bit for bit, does nothing on a finished run and
# refuses a missing or empty directory; a second signal stops at once.
add_test(NAME regression.shear_signal
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/prm/shear_signal.sh
          $<TARGET_FILE:cohflow> ${CMAKE_CURRENT_SOURCE_DIR}/prm/shear_tiny.prm
          ${CMAKE_CURRENT_BINARY_DIR}/shear_signal)
set_tests_properties(regression.shear_signal PROPERTIES
  LABELS regression TIMEOUT 600)

# The serial verbs (shear, dem-flow, verify) are refused under mpirun with
# more ranks, before any work: every rank would run the whole job into the
# same files.
cohflow_regression(shear_two_ranks VERB shear
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/shear_tiny.prm RANKS 2 LABELS mpi
  EXPECT_ERROR "shear runs on one process")
