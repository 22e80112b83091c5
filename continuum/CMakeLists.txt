# deal.II finite-element solvers. The only library that includes deal.II.
# Few, purposeful translation units: each deal.II one costs ~25 s and 1.3 GB.
# Two include deal.II (flow_solver.cc, nonlinear_solver.cc); the scenes
# (src/scenes/) and the rest are plain C++.
file(GLOB COHFLOW_CONTINUUM_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/src/scenes/*.cc)
add_library(cohflow_continuum STATIC ${COHFLOW_CONTINUUM_SOURCES})
target_include_directories(cohflow_continuum PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
deal_ii_setup_target(cohflow_continuum)
# deal_ii_setup_target uses the plain signature: so must we on this target.
target_link_libraries(cohflow_continuum cohflow_coupling)
