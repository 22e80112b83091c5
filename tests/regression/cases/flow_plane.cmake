# The default scene (README): cohesive inclined plane, profile against the
# recorded one. Newton stops at |R|/|F| <= 1e-7 and CG at 1e-8, so a
# different compiler or BLAS moves the profile by ~1e-7 relative; 1e-6
# relative (or 1e-6 absolute for the near-zero plug shear rates) is the margin.
cohflow_regression(flow_plane_cohesive VERB flow
  PRM ${PROJECT_SOURCE_DIR}/data/scenes/inclined_plane_cohesive.prm
  ABS 1e-6 REL 1e-6)
