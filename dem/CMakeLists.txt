# Contact dynamics: pure C++17 + Eigen, no deal.II, no I/O libraries.
file(GLOB COHFLOW_DEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(cohflow_dem STATIC ${COHFLOW_DEM_SOURCES})
target_include_directories(cohflow_dem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cohflow_dem PUBLIC Eigen3::Eigen Threads::Threads)
target_compile_options(cohflow_dem PRIVATE -Wall -Wextra)

# Instruction set of the engine. The NLGS sweep is a chain of dependent
# multiply-adds: built for x86-64-v3 (AVX2 + FMA: Haswell, Zen and later)
# it takes 23 % fewer instructions and 17-22 % less time per contact update
# (docs/performance.md). Off by default: the binary then runs on any x86-64
# and reproduces the recorded results bit for bit. With it the whole binary
# needs that instruction set (the linker may keep the engine's copy of an
# inline library function for everyone), and fused rounding
# changes the last bits, so trajectories (chaotic) and the DEM regression
# outputs differ (tests/regression/expected-<arch>/ holds the ones for
# x86-64-v3).
set(COHFLOW_DEM_ARCH "" CACHE STRING
  "-march for the DEM engine (e.g. x86-64-v3); empty: the compiler's default target")
if(COHFLOW_DEM_ARCH)
  include(CheckCXXCompilerFlag)
  # One cached result per value: a changed value is checked again.
  string(MAKE_C_IDENTIFIER "COHFLOW_MARCH_${COHFLOW_DEM_ARCH}_ACCEPTED" accepted)
  check_cxx_compiler_flag("-march=${COHFLOW_DEM_ARCH}" ${accepted})
  if(NOT ${accepted})
    message(FATAL_ERROR "COHFLOW_DEM_ARCH=${COHFLOW_DEM_ARCH}: the compiler does not accept -march=${COHFLOW_DEM_ARCH}")
  endif()
  target_compile_options(cohflow_dem PRIVATE -march=${COHFLOW_DEM_ARCH})
  # AVX raises Eigen's static alignment to 32 B: Matrix2d members would be
  # laid out differently in the engine and in its users built for the
  # default target. Keep 16 B wherever the engine's headers are seen. (Heap
  # alignment is not pinned: no dynamic-size Eigen object may cross the
  # engine's interface; none does.)
  target_compile_definitions(cohflow_dem PUBLIC
    EIGEN_MAX_STATIC_ALIGN_BYTES=16 COHFLOW_DEM_ARCH="${COHFLOW_DEM_ARCH}")
  message(STATUS "cohflow: DEM engine built with -march=${COHFLOW_DEM_ARCH}")
endif()
