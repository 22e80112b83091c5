# Regression cases: a parameter file in this folder (or data/), expected
# output in expected/<name>/. Update an expected file only after checking
# that the change in output is intended, and say so in the commit message.
find_program(NUMDIFF numdiff REQUIRED)

# Outputs of real DEM runs depend on the engine's arithmetic: a build with
# COHFLOW_DEM_ARCH set compares them with expected-<arch>/ (dem/CMakeLists.txt).
# An intended change of the engine renews expected/ and every expected-<arch>/
# (build with that option, check, copy).
set(COHFLOW_DEM_EXPECTED ${CMAKE_CURRENT_SOURCE_DIR}/expected)
if(COHFLOW_DEM_ARCH)
  set(COHFLOW_DEM_EXPECTED ${CMAKE_CURRENT_SOURCE_DIR}/expected-${COHFLOW_DEM_ARCH})
  if(NOT IS_DIRECTORY ${COHFLOW_DEM_EXPECTED})
    message(WARNING "COHFLOW_DEM_ARCH=${COHFLOW_DEM_ARCH}: no DEM regression outputs are recorded for it (${COHFLOW_DEM_EXPECTED}); the DEM comparisons (shear, calibrate_tiny*, calibrate_resume, calibrate_kill_mid_cell) are not registered")
    set(COHFLOW_DEM_EXPECTED "")
  endif()
endif()

# cohflow_regression(name VERB v PRM file [RANKS n] [ABS a] [REL r]
#                    [EXPECT_ERROR regex] [EXPECT_FAILURE regex]
#                    [LABELS l...] [DEM])
# EXPECT_ERROR: refused (exit 2); EXPECT_FAILURE: ran and failed (exit 1),
# saying why on stderr (run_regression.cmake).
# DEM: the output comes from DEM runs (expected files in COHFLOW_DEM_EXPECTED).
function(cohflow_regression name)
  # FROM_SOURCE_DIR: run in the repository root, as the README does (scenes
  # that name data files by relative path).
  cmake_parse_arguments(R "FROM_SOURCE_DIR;DEM" "VERB;PRM;RANKS;ABS;REL;EXPECT_ERROR;EXPECT_FAILURE" "LABELS" ${ARGN})
  if(NOT R_RANKS)
    set(R_RANKS 1)
  endif()
  if(NOT R_ABS)
    set(R_ABS 1e-12)
  endif()
  if(NOT R_REL)
    set(R_REL 1e-8)
  endif()
  set(expected_root ${CMAKE_CURRENT_SOURCE_DIR}/expected)
  if(R_DEM)
    if(NOT COHFLOW_DEM_EXPECTED)
      return()
    endif()
    set(expected_root ${COHFLOW_DEM_EXPECTED})
  endif()
  set(args -DCOHFLOW=$<TARGET_FILE:cohflow> -DVERB=${R_VERB}
    -DPRM=${R_PRM} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/${name}
    -DRANKS=${R_RANKS} -DMPIEXEC=${MPIEXEC_EXECUTABLE}
    -DNUMDIFF=${NUMDIFF} -DABS=${R_ABS} -DREL=${R_REL}
    -DEXPECTED_DIR=${expected_root}/${name})
  if(R_FROM_SOURCE_DIR)
    list(APPEND args -DWORKDIR=${PROJECT_SOURCE_DIR})
  endif()
  if(DEFINED R_EXPECT_ERROR)
    list(APPEND args "-DEXPECT_ERROR=${R_EXPECT_ERROR}")
  endif()
  if(DEFINED R_EXPECT_FAILURE)
    list(APPEND args "-DEXPECT_FAILURE=${R_EXPECT_FAILURE}")
  endif()
  add_test(NAME regression.${name}
    COMMAND ${CMAKE_COMMAND} ${args} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_regression.cmake)
  set(labels regression ${R_LABELS})
  if(R_RANKS GREATER 1)
    list(APPEND labels mpi)
  endif()
  set_tests_properties(regression.${name} PROPERTIES LABELS "${labels}"
    PROCESSORS ${R_RANKS} TIMEOUT 600)
endfunction()

# regression.NAME: `bash prm/SCRIPT COHFLOW SOURCE_DIR OUT` (OUT is
# NAME's directory in the build tree), a script that says what it checks.
function(cohflow_script_test name script timeout)
  add_test(NAME regression.${name}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/prm/${script}
            $<TARGET_FILE:cohflow> ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/${name})
  set_tests_properties(regression.${name} PROPERTIES LABELS regression
    TIMEOUT ${timeout})
endfunction()

file(GLOB case_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cases/*.cmake)
foreach(case ${case_files})
  include(${case})
endforeach()
