# The Linux port: SocketCAN + libsocketcan (leghal_linux), and legnode, one leg node as a
# process. The host tools (sim/gaitmaster, sim/legctl) use leghal_linux for their sockets.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SOCKETCAN REQUIRED IMPORTED_TARGET libsocketcan)

add_library(leghal_linux STATIC hal_linux.c)
target_include_directories(leghal_linux PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(leghal_linux PUBLIC _GNU_SOURCE LEG_VERSION="${PROJECT_VERSION}")
target_link_libraries(leghal_linux PUBLIC leghal legproto PkgConfig::SOCKETCAN)

# legnode needs the node core (firmware/node*.c).
file(GLOB LEG_NODE_IMPL ${PROJECT_SOURCE_DIR}/firmware/node.c)
if(LEG_NODE_IMPL)
  add_executable(legnode legnode.c)
  target_link_libraries(legnode PRIVATE leghal_linux legfw)
  install(TARGETS legnode RUNTIME DESTINATION bin)
  install(FILES legnode@.service DESTINATION lib/systemd/system)
endif()
