# Host helpers shared by the simulator, the replay tool and the plotter.
add_library(legsimcommon STATIC simsvg.c simscen.c simprofile.c simworld.c simplot.c simmaster.c simfootfall.c)
target_include_directories(legsimcommon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(legsimcommon PUBLIC _POSIX_C_SOURCE=200809L)
target_link_libraries(legsimcommon PUBLIC legproto m)
