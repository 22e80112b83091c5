# The default scene (README): cohesive inclined plane, profile against the
# recorded one. Newton stops at |R|/|F| <= 1e-7 and CG at 1e-8, so a
# different compiler or BLAS moves the profile by ~1e-7 relative; 1e-6
# relative (or 1e-6 absolute for the near-zero plug shear rates) is the margin.
cohflow_regression(flow_plane_cohesive VERB flow
  PRM ${PROJECT_SOURCE_DIR}/data/scenes/inclined_plane_cohesive.prm
  ABS 1e-6 REL 1e-6)
# The same plane as a periodic 2D strip on 2 ranks against the same profile:
# periodicity and zero lateral flux give one 1D solution, and the
# distributed run equals the serial one (tolerances as above).
cohflow_regression(flow_plane_periodic_mpi VERB flow RANKS 2
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/flow_plane_periodic.prm
  ABS 1e-6 REL 1e-6)
# README command (1): the same plane with the law fitted in the shipped DEM
# campaign table ("DEM table fit", data/rheology/paper_np1000_history/table.h5),
# run from the repository root as the README does. Tolerances as above.
cohflow_regression(flow_plane_dem_fit VERB flow FROM_SOURCE_DIR
  PRM ${PROJECT_SOURCE_DIR}/data/scenes/inclined_plane_dem.prm
  ABS 1e-6 REL 1e-6)
# An unconverged flow exits 1 and says why on stderr, also under --quiet.
cohflow_regression(flow_not_converged VERB flow
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/flow_unfinished.prm
  EXPECT_FAILURE "cohflow flow: not converged: .*Newton did not reach \\|R\\|/\\|F\\| <= 1e-07 \\(reached ")
