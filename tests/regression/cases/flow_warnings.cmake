# A converged flow far from its reference warns (prm/flow_reference_warning.sh).
add_test(NAME regression.flow_reference_warning
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/prm/flow_reference_warning.sh
          $<TARGET_FILE:cohflow> ${CMAKE_CURRENT_SOURCE_DIR}/prm/flow_regularization_far.prm
          ${CMAKE_CURRENT_BINARY_DIR}/flow_reference_warning)
set_tests_properties(regression.flow_reference_warning PROPERTIES LABELS regression TIMEOUT 300)
