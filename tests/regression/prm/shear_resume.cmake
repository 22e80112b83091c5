# An interrupted `cohflow shear` run resumed with --resume must give the
# same results as an uninterrupted one, bit for bit:
#   1. run PRM to the end in OUT/full;
#   2. run it in OUT/cut and kill it (execute_process TIMEOUT) once it has
#      written a checkpoint but before it has finished (the timeout grows
#      until both hold, so the test does not depend on the machine's speed);
#   3. cohflow shear --resume in OUT/cut; compare summary.json and the last
#      particle snapshot with OUT/full.
file(REMOVE_RECURSE ${OUT})
set(full ${OUT}/full)
set(cut ${OUT}/cut)
execute_process(COMMAND ${COHFLOW} shear ${PRM} --output ${full} --quiet
  RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "uninterrupted run failed (${rc}): ${err}")
endif()

# Fine steps: between the first checkpoint and the end of the run there may
# be only about a second, and the run's speed varies with the machine's load.
set(interrupted FALSE)
foreach(timeout 1 1.25 1.5 1.75 2 2.25 2.5 2.75 3 3.25 3.5 3.75 4 4.25 4.5
    4.75 5 5.5 6 6.5 7 8 9 10 12 14 17 20)
  file(REMOVE_RECURSE ${cut})
  execute_process(COMMAND ${COHFLOW} shear ${PRM} --output ${cut} --quiet
    TIMEOUT ${timeout} RESULT_VARIABLE rc ERROR_QUIET)
  if(EXISTS ${cut}/summary.json)
    message(FATAL_ERROR "the run finished within ${timeout} s before any "
      "interruption: use a longer scene")
  endif()
  if(EXISTS ${cut}/checkpoint.bin)
    set(interrupted TRUE)
    message(STATUS "killed after ${timeout} s with a checkpoint (${rc})")
    break()
  endif()
endforeach()
if(NOT interrupted)
  message(FATAL_ERROR "no checkpoint was written before the kill")
endif()

execute_process(COMMAND ${COHFLOW} shear ${PRM} --output ${cut} --resume --quiet
  RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "--resume failed (${rc}): ${err}")
endif()
file(GLOB last RELATIVE ${full} ${full}/particles_*.vtu)
list(SORT last)
list(GET last -1 last)
foreach(f summary.json ${last})
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${full}/${f} ${cut}/${f}
    RESULT_VARIABLE differ)
  if(differ)
    message(FATAL_ERROR "${f} of the resumed run differs from the uninterrupted one")
  endif()
endforeach()
message(STATUS "resumed run identical to the uninterrupted one (summary.json, ${last})")
