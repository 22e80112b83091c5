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
