# Google Benchmark programs for kernels: bench/<name>.cc -> bench_<name>.
# Run them on an idle machine; record results with the command in
# docs/performance.md. Benchmarks are never run as tests.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(REMOVE_ITEM bench_sources ${CMAKE_CURRENT_SOURCE_DIR}/flow_scaling.cc
                               ${CMAKE_CURRENT_SOURCE_DIR}/flow_assembly.cc)
foreach(source ${bench_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(bench_${name} ${source})
  target_link_libraries(bench_${name} PRIVATE cohflow_coupling benchmark::benchmark)
  target_compile_definitions(bench_${name} PRIVATE COHFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

# The end-to-end continuum study (design section 9) is a plain program, one
# timed solve per point, on the deal.II solver (deal.II's MPI/p4est start-up:
# plain target_link_libraries signature, as deal_ii_setup_target uses).
add_executable(bench_flow_scaling flow_scaling.cc)
deal_ii_setup_target(bench_flow_scaling)
target_link_libraries(bench_flow_scaling cohflow_continuum)

# The continuum's assembly kernel, a Google Benchmark on the deal.II solver.
add_executable(bench_flow_assembly flow_assembly.cc)
deal_ii_setup_target(bench_flow_assembly)
target_link_libraries(bench_flow_assembly cohflow_continuum benchmark::benchmark)
