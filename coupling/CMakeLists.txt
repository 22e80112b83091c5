# Rheology laws and tables (HDF5), fits, campaigns, coarse-graining, I/O
# rules. Depends on dem only; no deal.II.
set(version_source ${CMAKE_CURRENT_BINARY_DIR}/version_info.cc)
add_custom_target(cohflow_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUTPUT=${version_source} -DVERSION=${PROJECT_VERSION}
          -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
          -P ${PROJECT_SOURCE_DIR}/cmake/write_version.cmake
  BYPRODUCTS ${version_source}
  COMMENT "Recording the git revision")

file(GLOB COHFLOW_COUPLING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(cohflow_coupling STATIC ${COHFLOW_COUPLING_SOURCES} ${version_source})
add_dependencies(cohflow_coupling cohflow_version)
target_include_directories(cohflow_coupling PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(cohflow_coupling SYSTEM PUBLIC ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(cohflow_coupling PUBLIC ${HDF5_C_DEFINITIONS})
target_link_libraries(cohflow_coupling PUBLIC cohflow_dem ${HDF5_C_LIBRARIES} MPI::MPI_C)
target_compile_options(cohflow_coupling PRIVATE -Wall -Wextra)
