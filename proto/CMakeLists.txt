# The CAN message table, pack/unpack and log formats. Pure C: it builds for the boards too.
add_library(legproto INTERFACE)
target_include_directories(legproto INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
