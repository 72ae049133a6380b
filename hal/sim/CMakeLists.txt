# hal/sim: the in-memory CAN bus in virtual time and a gait master that drives it.
file(GLOB LEG_SIM_HAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(leghal_sim STATIC ${LEG_SIM_HAL_SOURCES})
target_include_directories(leghal_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(leghal_sim PUBLIC leghal legproto)
