# Simulator, replay and plot tests (labels property, replay, bench).
if(TARGET legsimcommon)
  leg_add_test(test_sim_scenario LABELS property SOURCES test_sim_scenario.c LIBS legsimcommon)
  leg_add_test(test_sim_world LABELS property SOURCES test_sim_world.c LIBS legsimcommon)
endif()
