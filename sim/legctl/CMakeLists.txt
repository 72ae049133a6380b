# legctl: parameters, commands and the live-node list over SocketCAN.
if(EXISTS ${PROJECT_SOURCE_DIR}/firmware/param.h)
  add_executable(legctl legctl.c)
  target_link_libraries(legctl PRIVATE leghal_linux legfw m)
endif()
