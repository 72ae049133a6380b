# gaitmaster: GAIT_CLOCK and MOTION broadcasts on SocketCAN, scripted, with the Froude gait choice.
add_executable(gaitmaster gaitmaster.c)
target_link_libraries(gaitmaster PRIVATE leghal_linux legfw m)
