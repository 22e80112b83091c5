# `cohflow verify` against a DEM layer at rest (the shipped Bo = 40 plane):
# said so, no relative errors (prm/verify_at_rest.sh).
add_test(NAME regression.verify_at_rest
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/prm/verify_at_rest.sh
          $<TARGET_FILE:cohflow> ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/verify_at_rest)
set_tests_properties(regression.verify_at_rest PROPERTIES LABELS regression TIMEOUT 300)
