# `cohflow bench`: accuracy studies of a shear and a flow scene, resumed
# without recomputing, a kernels study, and bad studies refused
# (bench_checks.sh).
add_test(NAME regression.bench
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/prm/bench_checks.sh
          $<TARGET_FILE:cohflow> ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/bench)
set_tests_properties(regression.bench PROPERTIES LABELS regression TIMEOUT 600)
