# hal/replay: one node fed from a log in virtual time (used by sim/legreplay and its tests).
add_library(leghal_replay STATIC replay_port.c)
target_include_directories(leghal_replay PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(leghal_replay PUBLIC leghal legproto leghal_sim)
