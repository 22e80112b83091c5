# `cohflow table export T.h5 --csv F --law NAME` adds law_q_over_p, the named
# law at each point's measured (I, eta):
# - on the closed-form table (data/rheology/closed_form_paper.h5, the paper's
#   law at its grid points, measured = target) "cohesive mu(I)" gives back
#   every point's q/p;
# - on the shipped campaign table it gives the values in EXPECTED_DIR/
#   paper_np1000_law.txt, written with the closed form evaluated outside the
#   program (the awk formula scripts/calibration_status used before it asked
#   the program: q/p = mu + k0 eta / (1 - beta ln(1 - Ic)) sqrt(1 - mu^2));
# - "DEM table fit" (the table's own fits) answers for every finished point;
# - an unknown law is refused with exit code 2 and no file.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})

# The values of column @name of a CSV file, one a line, into @result.
function(csv_column csv name result)
  file(STRINGS ${csv} lines)
  list(GET lines 0 header)
  string(REPLACE "," ";" header "${header}")
  list(FIND header ${name} k)
  if(k LESS 0)
    message(FATAL_ERROR "${csv}: no column ${name}")
  endif()
  list(REMOVE_AT lines 0)
  set(values "")
  foreach(line ${lines})
    string(REPLACE "," ";" fields "${line}")
    list(GET fields ${k} v)
    string(APPEND values "${v}\n")
  endforeach()
  set(${result} "${values}" PARENT_SCOPE)
endfunction()

function(export table law csv)
  execute_process(COMMAND ${COHFLOW} table export ${table} --csv ${csv} --law ${law}
    RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "table export ${table} --law '${law}': exit ${rc}\n${err}")
  endif()
endfunction()

function(same a b tolerance)
  execute_process(COMMAND ${NUMDIFF} -q -a 1e-12 -r ${tolerance} ${a} ${b}
    RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    execute_process(COMMAND ${NUMDIFF} -a 1e-12 -r ${tolerance} ${a} ${b})
    message(FATAL_ERROR "${a} and ${b} differ")
  endif()
endfunction()

export(${SOURCE_DIR}/data/rheology/closed_form_paper.h5 "cohesive mu(I)" ${OUT}/closed_form.csv)
csv_column(${OUT}/closed_form.csv q_over_p_mean table_values)
csv_column(${OUT}/closed_form.csv law_q_over_p law_values)
file(WRITE ${OUT}/closed_form_table.txt "${table_values}")
file(WRITE ${OUT}/closed_form_law.txt "${law_values}")
same(${OUT}/closed_form_table.txt ${OUT}/closed_form_law.txt 1e-9)

set(paper ${SOURCE_DIR}/data/rheology/paper_np1000/table.h5)
export(${paper} "cohesive mu(I)" ${OUT}/paper.csv)
csv_column(${OUT}/paper.csv law_q_over_p law_values)
file(WRITE ${OUT}/paper_np1000_law.txt "${law_values}")
same(${OUT}/paper_np1000_law.txt ${EXPECTED_DIR}/paper_np1000_law.txt 1e-9)

export(${paper} "DEM table fit" ${OUT}/fit.csv)
csv_column(${OUT}/fit.csv status status)
csv_column(${OUT}/fit.csv law_q_over_p law_values)
string(REPLACE "\n" ";" status "${status}")
string(REPLACE "\n" ";" law_values "${law_values}")
foreach(s v IN ZIP_LISTS status law_values)
  if(s STREQUAL "") # after the last line
    continue()
  endif()
  if(NOT s STREQUAL "not run" AND NOT v MATCHES "^[0-9]")
    message(FATAL_ERROR "DEM table fit: '${v}' at a point with status '${s}'")
  endif()
endforeach()

execute_process(COMMAND ${COHFLOW} table export ${paper} --csv ${OUT}/none.csv --law "no such law"
  RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR EXISTS ${OUT}/none.csv OR NOT err MATCHES "unknown rheology 'no such law'; registered: .*cohesive mu\\(I\\)")
  message(FATAL_ERROR "unknown law: exit ${rc}, expected 2 with the registered names and no file:\n${err}")
endif()
