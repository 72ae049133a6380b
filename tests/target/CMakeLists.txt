# Benchmarks and simulations that run on the Cortex-M4F under qemu (and on the host from the
# same sources). On the target the bench figures are instruction counts (hal/mps2/README.md).
leg_add_test(bench_node TARGET LABELS bench SOURCES bench_node.c LIBS legfw legproto
             TIMEOUT 600)
