# cohflow: continuum-coupled multiscale toolkit for dense cohesive granular
# flows. Layering (enforced by the target graph and by the `layering` test):
#   apps -> continuum -> coupling -> dem
# dem/ and coupling/ never include deal.II; only continuum/ and apps/ do.
cmake_minimum_required(VERSION 3.18)

find_package(deal.II 9.4 REQUIRED
  HINTS ${DEAL_II_DIR} $ENV{DEAL_II_DIR} /usr/share/cmake/deal.II)
deal_ii_initialize_cached_variables()

project(cohflow VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE MATCHES "^(Release|Debug)$")
  message(FATAL_ERROR
    "Pass -DCMAKE_BUILD_TYPE=Release or Debug (deal.II turns anything else "
    "into Debug silently).")
endif()

# deal_ii_initialize_cached_variables() leaves CMAKE_CXX_FLAGS_RELEASE empty
# and deal.II's own flags reach only targets passed to deal_ii_setup_target:
# without this, the deal.II-free libraries (dem, coupling), their tests and
# benchmarks would build at -O0 in a Release build.
add_compile_options("$<$<AND:$<CONFIG:Release>,$<COMPILE_LANGUAGE:CXX>>:-O3>")
add_compile_definitions("$<$<CONFIG:Release>:NDEBUG>")

# AddressSanitizer and UndefinedBehaviorSanitizer on cohflow's own code:
# every target built here compiles and links with them; deal.II, PETSc,
# Trilinos, HDF5 and MPI are the system's prebuilt libraries, without.
# DEVELOPERS.md says how to run the tests under them.
option(COHFLOW_SANITIZE "Build cohflow's code with -fsanitize=address,undefined" OFF)
if(COHFLOW_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# The HDF5 that deal.II links is the Open MPI build.
set(HDF5_PREFER_PARALLEL ON)
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "cohflow needs the parallel (Open MPI) HDF5 that deal.II links: apt-get install libhdf5-openmpi-dev")
endif()
find_package(MPI REQUIRED COMPONENTS C CXX)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark QUIET)
find_package(Threads REQUIRED)


enable_testing()
include(GoogleTest)

# Formatting with deal.II's style (clang-format 14); before tests/, whose
# format test needs CLANG_FORMAT on the first configure too.
find_program(CLANG_FORMAT NAMES clang-format-14 clang-format)
if(CLANG_FORMAT)
  file(GLOB_RECURSE COHFLOW_FORMAT_SOURCES CONFIGURE_DEPENDS
    ${PROJECT_SOURCE_DIR}/dem/*.h ${PROJECT_SOURCE_DIR}/dem/*.cc
    ${PROJECT_SOURCE_DIR}/coupling/*.h ${PROJECT_SOURCE_DIR}/coupling/*.cc
    ${PROJECT_SOURCE_DIR}/continuum/*.h ${PROJECT_SOURCE_DIR}/continuum/*.cc
    ${PROJECT_SOURCE_DIR}/apps/*.h ${PROJECT_SOURCE_DIR}/apps/*.cc
    ${PROJECT_SOURCE_DIR}/tests/*.h ${PROJECT_SOURCE_DIR}/tests/*.cc
    ${PROJECT_SOURCE_DIR}/bench/*.cc)
  add_custom_target(format
    COMMAND ${CLANG_FORMAT} -i ${COHFLOW_FORMAT_SOURCES}
    COMMENT "clang-format (deal.II style)")
  add_custom_target(check_format
    COMMAND ${CLANG_FORMAT} --dry-run --Werror ${COHFLOW_FORMAT_SOURCES}
    COMMENT "Checking deal.II formatting")
endif()

# libFuzzer targets (tests/fuzz/README.md): clang, in a build of their own;
# every library of the project is instrumented for them.
option(COHFLOW_FUZZ "build the libFuzzer targets (clang)" OFF)
if(COHFLOW_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "COHFLOW_FUZZ needs clang: -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_C_COMPILER=clang-14")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address)
  add_link_options(-fsanitize=address)
endif()

add_subdirectory(dem)
add_subdirectory(coupling)
add_subdirectory(continuum)
add_subdirectory(apps)
add_subdirectory(tests)
if(COHFLOW_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(benchmark_FOUND)
  add_subdirectory(bench)
endif()
