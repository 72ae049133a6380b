leg_add_test(test_legmath TARGET LABELS unit SOURCES test_legmath.c LIBS legfw)
