# Protocol table, pack/unpack, candump logs, derived artefacts, interop with the real tools.
leg_add_test(test_proto_table TARGET LABELS unit SOURCES test_proto_table.c LIBS legproto)

if(CMAKE_CROSSCOMPILING)
  return()
endif()

# Derived artefacts stay identical to what the table generates.
add_test(NAME test_proto_dbc
         COMMAND ${CMAKE_COMMAND} -E compare_files ${LEG_DBC} ${PROJECT_SOURCE_DIR}/proto/legnode.dbc)
add_test(NAME test_proto_readme COMMAND protogen readme ${PROJECT_SOURCE_DIR}/proto/README.md)
set_tests_properties(test_proto_dbc test_proto_readme PROPERTIES LABELS unit)
