# `cohflow verify` against a DEM layer at rest (the shipped Bo = 40 plane):
# said so, no relative errors (prm/verify_at_rest.sh).
add_test(NAME regression.verify_at_rest
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/prm/verify_at_rest.sh
          $<TARGET_FILE:cohflow> ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/verify_at_rest)
set_tests_properties(regression.verify_at_rest PROPERTIES LABELS regression TIMEOUT 300)
# Every shipped verification case runs on its shipped DEM flow
# (prm/verify_shipped.sh).
add_test(NAME regression.verify_shipped_cases
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/prm/verify_shipped.sh
          $<TARGET_FILE:cohflow> ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/verify_shipped)
set_tests_properties(regression.verify_shipped_cases PROPERTIES LABELS regression TIMEOUT 600)
