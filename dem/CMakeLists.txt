# Contact dynamics: pure C++17 + Eigen, no deal.II, no I/O libraries.
file(GLOB COHFLOW_DEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(cohflow_dem STATIC ${COHFLOW_DEM_SOURCES})
target_include_directories(cohflow_dem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cohflow_dem PUBLIC Eigen3::Eigen Threads::Threads)
target_compile_options(cohflow_dem PRIVATE -Wall -Wextra)
