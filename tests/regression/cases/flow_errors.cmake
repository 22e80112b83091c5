# A genuinely stalled solve (no steady flow with the table's points: a
# non-monotone flow curve) exits 1 and says how far above its round-off floor
# the residual stopped: not a round-off limit.
cohflow_regression(flow_stalled VERB flow FROM_SOURCE_DIR
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/flow_stalled_table.prm
  EXPECT_FAILURE "cohflow flow: not converged: .*Newton did not reach \\|R\\|/\\|F\\| <= 1e-07 \\(reached 0\\.3[0-9]*, [0-9.e+]+ times its round-off floor [0-9.e-]+ and above the floor's worst case [0-9.e-]+: not a round-off limit\\)")
# `cohflow flow` refuses unphysical scenes before any work.
cohflow_regression(flow_angle_out_of_range VERB flow
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/flow_steep_angle.prm
  EXPECT_ERROR "flow_steep_angle.prm:3: parameter 'Scene/Angle': .*no steady flow")
cohflow_regression(flow_unknown_model VERB flow
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/flow_unknown_model.prm
  EXPECT_ERROR "Line <3>.*Model.*cohesive mu\\(I\\)")
cohflow_regression(flow_wide_chute VERB flow
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/flow_wide_chute.prm
  EXPECT_ERROR "parameter 'Scene/Confining pressure': .*no steady flow")
cohflow_regression(flow_missing_table VERB flow
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/flow_missing_table.prm
  EXPECT_ERROR "flow_missing_table.prm:5: parameter 'Rheology/Table file': rheology table 'no/such/table.h5' does not exist")
cohflow_regression(flow_fit_without_cohesion VERB flow FROM_SOURCE_DIR
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/flow_fit_without_cohesion.prm
  EXPECT_ERROR "flow_fit_without_cohesion.prm:5: parameter 'Rheology/Table file': rheology table 'data/rheology/area_fraction_np1000_eta0/table.h5': the 'cohesion' fit of the table failed: no eta > 0 points")
# A mesh that cannot fit into memory is refused with the estimate, before
# any work (it ran until std::bad_alloc).
cohflow_regression(flow_huge_mesh VERB flow
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/flow_huge_mesh.prm
  EXPECT_ERROR "flow_huge_mesh.prm:9: parameter 'Discretization/Global refinements': the mesh would have about [0-9.e+]+ cells and [0-9.e+]+ DoFs \\(Q2\\), about [0-9.e+]+ GB of memory, more than the [0-9.e+]+ GB of the machines")
# A law without an adhesion index (mu(I)) with a nonzero adhesion force
# would ignore fc: refused, naming the Model line and the Adhesion force.
cohflow_regression(flow_mu_i_with_adhesion VERB flow
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/flow_mu_i_with_adhesion.prm
  EXPECT_ERROR "flow_mu_i_with_adhesion.prm:5: parameter 'Rheology/Model': Model = mu\\(I\\) does not use the grains' adhesion force, but Grains/Adhesion force = 1 N/m is set: use a cohesive model .* or set Grains/Adhesion force = 0")
# A NaN residual stops the solve at once, naming where it appeared (the
# stage, epsilon, the DoFs); no "no flow" diagnosis of the stopped state.
cohflow_regression(flow_nan_residual VERB flow
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/flow_nan.prm
  EXPECT_FAILURE "cohflow flow: not converged: .*stopped: the residual \\|R\\|/\\|F\\| is NaN at the start of the nonlinear solve at regularization epsilon = 1e-300 \\(Nonlinear solver/Regularization = 1e-300, [0-9]+ DoFs\\)[^\n]*\n$")
