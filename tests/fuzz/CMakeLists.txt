# libFuzzer targets (clang only; -DCOHFLOW_FUZZ=ON in a build of their own,
# tests/fuzz/README.md). Every library of the project is instrumented
# (coverage and AddressSanitizer, set in the top-level CMakeLists.txt);
# deal.II and HDF5 are not.
add_executable(fuzz_table_reader table_reader.cc)
target_link_libraries(fuzz_table_reader PRIVATE cohflow_coupling)
target_link_options(fuzz_table_reader PRIVATE -fsanitize=fuzzer,address)
target_compile_options(fuzz_table_reader PRIVATE -fsanitize=fuzzer,address)

add_executable(fuzz_parameter_file parameter_file.cc
  ${PROJECT_SOURCE_DIR}/apps/parameter_file.cc
  ${PROJECT_SOURCE_DIR}/apps/shear_parameters.cc
  ${PROJECT_SOURCE_DIR}/apps/calibrate_parameters.cc)
target_include_directories(fuzz_parameter_file PRIVATE ${PROJECT_SOURCE_DIR}/apps)
deal_ii_setup_target(fuzz_parameter_file)
target_link_libraries(fuzz_parameter_file cohflow_coupling)
target_link_options(fuzz_parameter_file PRIVATE -fsanitize=fuzzer,address)
target_compile_options(fuzz_parameter_file PRIVATE -fsanitize=fuzzer,address)

# A short run of each over its seed corpus, so that a reader change that
# crashes on a shipped file is caught where the fuzzers are built.
foreach(target table_reader parameter_file)
  if(target STREQUAL table_reader)
    set(corpus table)
  else()
    set(corpus parameters)
  endif()
  # New inputs go to the first directory (the build tree's), never into
  # the seed corpus; findings are written to the build tree too.
  set(scratch ${CMAKE_CURRENT_BINARY_DIR}/corpus_${corpus})
  file(MAKE_DIRECTORY ${scratch})
  # The table reader runs without leak detection and with malloc
  # returning null for absurd sizes, as it does outside AddressSanitizer:
  # HDF5 1.10 leaks the object-header cache entry of an object it fails to
  # open in a damaged file (inside H5Dopen2), and asks its allocator for
  # whatever size a damaged header claims (inside H5C_protect), failing
  # cleanly when it gets null (tests/fuzz/README.md). Neither is ours.
  set(leaks)
  set(environment)
  if(target STREQUAL table_reader)
    set(leaks -detect_leaks=0)
    set(environment ASAN_OPTIONS=allocator_may_return_null=1:detect_leaks=0)
  endif()
  add_test(NAME fuzz.${target}
    COMMAND fuzz_${target} -runs=2000 -max_total_time=60 -timeout=10 ${leaks}
            -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/
            ${scratch} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${corpus})
  set_tests_properties(fuzz.${target} PROPERTIES LABELS fuzz TIMEOUT 300
    ENVIRONMENT "${environment}")
endforeach()
