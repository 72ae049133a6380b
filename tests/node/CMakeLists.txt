# Node tests: the HAL sim bus, the clock tracker, the parameter service and the node's fault
# matrix, all in virtual time on hal/sim (deterministic: fixed seeds).
leg_add_test(test_gclock TARGET LABELS unit SOURCES test_gclock.c LIBS legfw)
leg_add_test(test_param TARGET LABELS unit SOURCES test_param.c LIBS legfw)
if(NOT CMAKE_CROSSCOMPILING)
  leg_add_test(test_sim_bus LABELS unit SOURCES test_sim_bus.c LIBS leghal_sim)
  leg_add_test(test_node_matrix LABELS property SOURCES test_node_matrix.c node_harness.c
               LIBS legfw leghal_sim)
endif()
