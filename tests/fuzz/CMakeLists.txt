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

# Each target over its seed corpus, without mutating it: a reader change
# that crashes on a shipped file is caught where the fuzzers are built.
# (Fuzzing proper, which finds HDF5's own crashes within seconds, is run by
# hand: tests/fuzz/README.md.) The table reader runs with malloc returning
# null for absurd sizes, as it does outside AddressSanitizer, and without
# leak detection: HDF5 1.10 asks for whatever size a damaged header claims
# (inside H5C_protect) and fails cleanly on null, and it leaks the cache
# entry of an object it fails to open (inside H5Dopen2). Neither is ours.
foreach(target table_reader parameter_file)
  if(target STREQUAL table_reader)
    set(corpus table)
    set(environment ASAN_OPTIONS=allocator_may_return_null=1:detect_leaks=0)
  else()
    set(corpus parameters)
    set(environment)
  endif()
  file(GLOB seeds CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${corpus}/*)
  add_test(NAME fuzz.${target} COMMAND fuzz_${target} ${seeds})
  set_tests_properties(fuzz.${target} PROPERTIES LABELS fuzz TIMEOUT 300
    ENVIRONMENT "${environment}")
endforeach()
