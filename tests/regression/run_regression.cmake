# Runs one regression case:
#   cohflow VERB PRM --output OUT --force --quiet   (under mpirun if RANKS>1)
# then compares every file of EXPECTED_DIR with the same file in OUT using
# numdiff (absolute tolerance ABS, relative tolerance REL).
# With EXPECT_ERROR=regex the run must fail with exit code 2, print a
# message matching the regex, and leave OUT without results.
# With EXPECT_FAILURE=regex the run must end with exit code 1 (it ran and
# did not succeed, e.g. a flow that did not converge) and say why on stderr
# in words matching the regex.
file(REMOVE_RECURSE ${OUT})
set(command ${COHFLOW} ${VERB} ${PRM} --output ${OUT} --force --quiet)
if(RANKS GREATER 1)
  # As root (CI, containers) Open MPI needs --allow-run-as-root; 2 ranks on a
  # machine that may report fewer slots need --oversubscribe.
  set(command ${MPIEXEC} --allow-run-as-root --oversubscribe -np ${RANKS} ${command})
endif()
if(NOT DEFINED WORKDIR)
  set(WORKDIR ${CMAKE_CURRENT_BINARY_DIR})
endif()
execute_process(COMMAND ${command} WORKING_DIRECTORY ${WORKDIR}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)

# A run that must not succeed: refused (2) or ran and failed (1).
if(DEFINED EXPECT_ERROR OR DEFINED EXPECT_FAILURE)
  if(DEFINED EXPECT_ERROR)
    set(expected_rc 2)
    set(expected_message "${EXPECT_ERROR}")
  else()
    set(expected_rc 1)
    set(expected_message "${EXPECT_FAILURE}")
  endif()
  if(NOT rc EQUAL expected_rc)
    message(FATAL_ERROR "expected exit code ${expected_rc}, got ${rc}\n${out}\n${err}")
  endif()
  if(NOT err MATCHES "${expected_message}")
    message(FATAL_ERROR "stderr does not match '${expected_message}':\n${err}")
  endif()
  if(DEFINED EXPECT_ERROR AND EXISTS ${OUT})
    file(GLOB written ${OUT}/*)
    if(written)
      message(FATAL_ERROR "a refused run wrote files: ${written}")
    endif()
  endif()
  message(STATUS "exit code ${rc} as expected: ${err}")
  return()
endif()

if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cohflow failed (${rc}):\n${out}\n${err}")
endif()
file(GLOB expected RELATIVE ${EXPECTED_DIR} ${EXPECTED_DIR}/*)
if(NOT expected)
  message(FATAL_ERROR "no expected files in ${EXPECTED_DIR}")
endif()
foreach(f ${expected})
  execute_process(COMMAND ${NUMDIFF} -q -a ${ABS} -r ${REL}
      ${EXPECTED_DIR}/${f} ${OUT}/${f}
    RESULT_VARIABLE diff_rc OUTPUT_VARIABLE diff_out ERROR_VARIABLE diff_err)
  if(NOT diff_rc EQUAL 0)
    execute_process(COMMAND ${NUMDIFF} -a ${ABS} -r ${REL}
        ${EXPECTED_DIR}/${f} ${OUT}/${f} OUTPUT_VARIABLE diff_out)
    message(FATAL_ERROR "${f} differs from the expected output:\n${diff_out}")
  endif()
endforeach()
