# Unit tests (GoogleTest, label `unit`), regression tests that run `cohflow`
# on a parameter file and compare with expected output (label `regression`),
# MPI runs on 2 ranks (label `mpi`), numerical hard cases (label `stability`).

set(COHFLOW_MPIEXEC ${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe)

# One GoogleTest executable per library keeps link time down.
function(cohflow_unit_tests name dir)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cc)
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${sources})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    COHFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    COHFLOW_BINARY="$<TARGET_FILE:cohflow>")
  if(ARGN)
    target_link_libraries(${name} ${ARGN} GTest::gtest_main)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS unit TIMEOUT 300 DISCOVERY_TIMEOUT 60)
endfunction()

cohflow_unit_tests(test_dem dem cohflow_dem)
cohflow_unit_tests(test_coupling coupling cohflow_coupling)

# Tests of deal.II-linking code: continuum and the command line.
file(GLOB sources CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/continuum/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/apps/*.cc)
add_executable(test_app ${sources} ${CMAKE_CURRENT_SOURCE_DIR}/mpi_gtest_main.cc)
# continuum/src: the solver's deal.II helpers tested on their own.
target_include_directories(test_app PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/continuum/src)
target_compile_definitions(test_app PRIVATE
  COHFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  COHFLOW_BINARY="$<TARGET_FILE:cohflow>")
deal_ii_setup_target(test_app)
target_link_libraries(test_app cohflow_app GTest::gtest)
add_dependencies(test_app cohflow)
gtest_discover_tests(test_app TEST_FILTER "-Stability.*"
  PROPERTIES LABELS unit TIMEOUT 300 DISCOVERY_TIMEOUT 60)
# Numerical hard cases of the continuum solver (tests/continuum/stability_test.cc).
gtest_discover_tests(test_app TEST_FILTER "Stability.*"
  PROPERTIES LABELS stability TIMEOUT 300 DISCOVERY_TIMEOUT 60)

# Layering: dem/ and coupling/ include no deal.II and nothing above them.
add_test(NAME layering
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.cmake)
set_tests_properties(layering PROPERTIES LABELS unit)

# Formatting (deal.II style).
if(CLANG_FORMAT)
  add_test(NAME format
    COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target check_format)
  set_tests_properties(format PROPERTIES LABELS unit)
endif()

add_subdirectory(regression)

# The driver's rank-0 checks and broadcasts, on 2 ranks.
add_test(NAME mpi.driver
  COMMAND ${COHFLOW_MPIEXEC} -np 2 $<TARGET_FILE:test_app> --gtest_filter=DriverTest.*)
set_tests_properties(mpi.driver PROPERTIES LABELS "mpi;unit" PROCESSORS 2 TIMEOUT 120)
