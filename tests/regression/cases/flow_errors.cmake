# `cohflow flow` refuses unphysical scenes before any work.
cohflow_regression(flow_angle_out_of_range VERB flow
  PRM ${CMAKE_CURRENT_SOURCE_DIR}/prm/flow_steep_angle.prm
  EXPECT_ERROR "flow_steep_angle.prm:3: parameter 'Scene/Angle': .*no steady flow")
