# The node core: every .c file here goes into one static library, for the host and the boards.
file(GLOB LEG_FW_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(legfw STATIC ${LEG_FW_SOURCES})
target_include_directories(legfw PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(legfw PUBLIC legproto leghal)
if(NOT CMAKE_CROSSCOMPILING)
  target_link_libraries(legfw PUBLIC m)
endif()
leg_embedded_flags(legfw)
