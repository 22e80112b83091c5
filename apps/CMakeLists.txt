# The `cohflow` executable: thin mains over the libraries. Parameter-file
# glue (deal.II ParameterHandler) for the dem/ and coupling/ structs lives
# here, so that those libraries stay free of deal.II.
file(GLOB COHFLOW_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
list(REMOVE_ITEM COHFLOW_APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cc)
add_library(cohflow_app STATIC ${COHFLOW_APP_SOURCES})
target_include_directories(cohflow_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
deal_ii_setup_target(cohflow_app)
target_link_libraries(cohflow_app cohflow_continuum CLI11::CLI11)

add_executable(cohflow main.cc)
deal_ii_setup_target(cohflow)
target_link_libraries(cohflow cohflow_app)

# The machine description of `cohflow bench` kernels names the flags.
string(TOUPPER "${CMAKE_BUILD_TYPE}" build_type_upper)
target_compile_definitions(cohflow_app PRIVATE
  "COHFLOW_BUILD_FLAGS=\"${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}, ${CMAKE_BUILD_TYPE}: ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${build_type_upper}}\"")
