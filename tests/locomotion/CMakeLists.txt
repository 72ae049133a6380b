# Locomotion core: gait library, trajectories, IK and transitions. All of them also run on
# the Cortex-M4 target under qemu (TARGET), with iteration counts divided by LEG_TEST_SCALE.
leg_add_test(test_gait TARGET LABELS unit property SOURCES test_gait.c LIBS legfw)
leg_add_test(test_leg_ik TARGET LABELS unit property SOURCES test_leg_ik.c LIBS legfw TIMEOUT 600)
leg_add_test(test_traj TARGET LABELS unit property SOURCES test_traj.c LIBS legfw)
leg_add_test(test_gait_transition TARGET LABELS property SOURCES test_gait_transition.c
             LIBS legfw TIMEOUT 600)
