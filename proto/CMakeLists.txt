# The CAN message table, pack/unpack and log formats.
# legproto: freestanding (no heap, no stdio); linked into the board firmware too.
add_library(legproto STATIC proto_table.c proto_pack.c proto_log.c)
target_include_directories(legproto PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
leg_embedded_flags(legproto)
if(NOT CMAKE_CROSSCOMPILING)
  # legproto_host: the stdio streaming reader and writer of candump logs (host tools only).
  add_library(legproto_host STATIC proto_log_io.c)
  target_link_libraries(legproto_host PUBLIC legproto)
endif()
