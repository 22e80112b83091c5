# Stops a tiny campaign after one cell, resumes it, and checks that the
# resumed table equals the uninterrupted one and that nothing ran twice.
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${COHFLOW} calibrate ${PRM} --output ${OUT} --max-cells 1
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES "1 cells run.*3 cells still to run")
  message(FATAL_ERROR "first session (${rc}):\n${out}\n${err}")
endif()
if(EXISTS ${OUT}/table.csv)
  message(FATAL_ERROR "an unfinished campaign wrote table.csv")
endif()
execute_process(COMMAND ${COHFLOW} calibrate ${PRM} --output ${OUT}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "--force")
  message(FATAL_ERROR "a second run without --resume was not refused (${rc}):\n${out}\n${err}")
endif()
execute_process(COMMAND ${COHFLOW} calibrate ${PRM} --output ${OUT} --resume
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES "resuming.*with 1 of 4 cells done.*3 cells run in .* \\(1 already done, 0 failed\\)")
  message(FATAL_ERROR "resumed session (${rc}):\n${out}\n${err}")
endif()
execute_process(COMMAND ${NUMDIFF} -q -a 1e-9 -r 1e-7 ${EXPECTED} ${OUT}/table.csv
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the resumed table differs from the uninterrupted one")
endif()
execute_process(COMMAND ${COHFLOW} table info ${OUT}/table.h5
  RESULT_VARIABLE rc OUTPUT_VARIABLE out)
if(NOT rc EQUAL 0 OR NOT out MATCHES "= 4 cells; 4 run")
  message(FATAL_ERROR "table info (${rc}):\n${out}")
endif()

# The same with a real kill (execute_process TIMEOUT) once at least one cell
# is in the table and before the campaign has finished; the timeout grows
# until both hold, so the test does not depend on the machine's speed.
set(killed ${OUT}/killed)
set(interrupted FALSE)
foreach(timeout 1 2 3 4 6 8 11 15 20 30)
  file(REMOVE_RECURSE ${killed})
  execute_process(COMMAND ${COHFLOW} calibrate ${PRM} --output ${killed} --quiet
    TIMEOUT ${timeout} RESULT_VARIABLE rc ERROR_QUIET)
  if(EXISTS ${killed}/table.csv)
    message(FATAL_ERROR "the campaign finished within ${timeout} s before any "
      "interruption: use a longer one")
  endif()
  execute_process(COMMAND ${COHFLOW} table info ${killed}/table.h5
    RESULT_VARIABLE info_rc OUTPUT_VARIABLE info)
  if(info_rc EQUAL 0 AND info MATCHES "cells; ([123]) run")
    set(done_before ${CMAKE_MATCH_1})
    set(interrupted TRUE)
    message(STATUS "killed after ${timeout} s with ${done_before} cells done")
    break()
  endif()
endforeach()
if(NOT interrupted)
  message(FATAL_ERROR "no cell was persisted before the kill")
endif()
math(EXPR missing "4 - ${done_before}")
execute_process(COMMAND ${COHFLOW} calibrate ${PRM} --output ${killed} --resume
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES "${missing} cells run in .* \\(${done_before} already done, 0 failed\\)")
  message(FATAL_ERROR "resume after the kill (${rc}):\n${out}\n${err}")
endif()
execute_process(COMMAND ${NUMDIFF} -q -a 1e-9 -r 1e-7 ${EXPECTED} ${killed}/table.csv
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the table resumed after a kill differs from the uninterrupted one")
endif()
