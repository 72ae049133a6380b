# Node tests: the HAL sim bus, the clock tracker, the parameter service and the node's fault
# matrix, all in virtual time on hal/sim (deterministic: fixed seeds).
if(NOT CMAKE_CROSSCOMPILING)
  leg_add_test(test_sim_bus LABELS unit SOURCES test_sim_bus.c LIBS leghal_sim)
endif()
