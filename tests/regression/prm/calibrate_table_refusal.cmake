# `cohflow table` refuses a missing, foreign or truncated table with exit
# code 2 and a message naming the file.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
file(WRITE ${OUT}/garbage.h5 "not an HDF5 file\n")
foreach(case missing.h5 garbage.h5)
  execute_process(COMMAND ${COHFLOW} table info ${OUT}/${case}
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 2 OR NOT err MATCHES "${case}")
    message(FATAL_ERROR "${case}: expected exit code 2 naming the file, got ${rc}:\n${err}")
  endif()
endforeach()
execute_process(COMMAND ${COHFLOW} table export ${OUT}/garbage.h5 --csv ${OUT}/x.csv
  RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR EXISTS ${OUT}/x.csv)
  message(FATAL_ERROR "export of a garbage table: ${rc}\n${err}")
endif()
