# Cohesive inclined channel (p4est cross-section with one adaptive cycle) on
# 1 and on 2 ranks against the same expected profile: the distributed run
# equals the serial one to solver tolerance. Tolerances: the nonlinear
# residual is 1e-10 ||F|| and CG stops at 1e-10; AMG differs with the
# partition, so iterates differ at ~1e-9 relative. The shear rate in the plug
# is a small difference of nearly equal velocities (|grad u| ~ 1e-4 1/s from
# u ~ 0.5 m/s), hence the absolute tolerance 1e-6 on top of 1e-6 relative.
cohflow_regression(flow_channel VERB flow
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/flow_channel_small.prm
  ABS 1e-6 REL 1e-6)
cohflow_regression(flow_channel_mpi VERB flow RANKS 2
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/flow_channel_small.prm
  ABS 1e-6 REL 1e-6)
# The VTU output marks the values at the pressure floor and where Ic was
# clamped (prm/flow_vtu_marks.sh).
add_test(NAME regression.flow_vtu_marks
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/prm/flow_vtu_marks.sh
          $<TARGET_FILE:cohflow> ${CMAKE_CURRENT_SOURCE_DIR}/prm/flow_channel_small.prm
          ${CMAKE_CURRENT_BINARY_DIR}/flow_vtu_marks)
set_tests_properties(regression.flow_vtu_marks PROPERTIES LABELS regression TIMEOUT 300)
