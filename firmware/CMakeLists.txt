# The node core: every .c file here goes into one static library, for the host and the boards.
file(GLOB LEG_FW_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(legfw STATIC ${LEG_FW_SOURCES})
target_include_directories(legfw PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(legfw PUBLIC legproto leghal)
if(NOT CMAKE_CROSSCOMPILING)
  target_link_libraries(legfw PUBLIC m)
endif()
leg_embedded_flags(legfw)
# On the boards, the tick's two files with its fixed three-joint loops (and the leg's
# plan loops) get their loops peeled: the walking tick is about 23 instructions cheaper, a
# gait switch's worst tick about 80, for about 0.8 KB of flash (tests/target bench_node;
# firmware/README.md, "Cost of one node"). Peeling changes no result, only the code's shape.
if(CMAKE_CROSSCOMPILING)
  set_source_files_properties(node_decide.c node_leg.c PROPERTIES COMPILE_OPTIONS -fpeel-loops)
endif()
