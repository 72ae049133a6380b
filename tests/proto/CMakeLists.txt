# Protocol table, pack/unpack, candump logs, derived artefacts, interop with the real tools.
leg_add_test(test_proto_table TARGET LABELS unit SOURCES test_proto_table.c LIBS legproto)
