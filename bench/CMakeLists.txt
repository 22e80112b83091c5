# Google Benchmark programs for kernels: bench/<name>.cc -> bench_<name>.
# Run them on an idle machine; record results with the command in
# docs/performance.md. Benchmarks are never run as tests.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
foreach(source ${bench_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(bench_${name} ${source})
  target_link_libraries(bench_${name} PRIVATE cohflow_coupling benchmark::benchmark)
endforeach()
