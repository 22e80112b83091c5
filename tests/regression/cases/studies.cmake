# The study scenes are what scripts/studies writes from
# data/scenes/studies/studies.txt and base/ (that each parses is
# StudyScenes.EveryStudyFileParses in test_app).
add_test(NAME studies_generated
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/studies --check
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(studies_generated PROPERTIES LABELS unit TIMEOUT 60)
