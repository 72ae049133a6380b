# The CAN message table, pack/unpack and log formats.
# legproto: freestanding (no heap, no stdio); linked into the board firmware too. The
# per-message pack/unpack (proto_pack_gen.c) is generated from the table by protogen and
# committed, so that cross builds need no host tool; test_proto_gen_c keeps it current.
add_library(legproto STATIC proto_table.c proto_pack.c ${CMAKE_CURRENT_SOURCE_DIR}/proto_pack_gen.c
                            proto_log.c proto_bytes.c)
target_include_directories(legproto PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
leg_embedded_flags(legproto)
if(NOT CMAKE_CROSSCOMPILING)
  # legproto_host: the stdio streaming reader and writer of candump logs (host tools only).
  add_library(legproto_host STATIC proto_log_io.c)
  target_link_libraries(legproto_host PUBLIC legproto)
  # fileno and fstat: the reader tells a regular file from a pipe
  target_compile_definitions(legproto_host PRIVATE _POSIX_C_SOURCE=200809L)
endif()

if(NOT CMAKE_CROSSCOMPILING)
  # Everything derived from the table: the DBC file and the per-message C (built, and kept
  # identical to the committed proto/legnode.dbc and proto/proto_pack_gen.c by tests) and the
  # generated sections of proto/README.md. protogen reads the table alone (not legproto), so a
  # table change that breaks the committed C can still be regenerated.
  add_executable(protogen gen/protogen.c proto_table.c)
  target_link_libraries(protogen PRIVATE m)
  target_include_directories(protogen PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  set(LEG_DBC ${CMAKE_CURRENT_BINARY_DIR}/legnode.dbc)
  add_custom_command(OUTPUT ${LEG_DBC}
                     COMMAND protogen dbc 8 > ${LEG_DBC}
                     DEPENDS protogen
                     COMMENT "Generating legnode.dbc from the message table")
  # (in a folder of its own: the build compiles the committed copy, never this one)
  set(LEG_GEN_C ${CMAKE_CURRENT_BINARY_DIR}/generated/proto_pack_gen.c)
  add_custom_command(OUTPUT ${LEG_GEN_C}
                     COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated
                     COMMAND protogen c > ${LEG_GEN_C}
                     DEPENDS protogen
                     COMMENT "Generating proto_pack_gen.c from the message table")
  add_custom_target(proto_dbc ALL DEPENDS ${LEG_DBC} ${LEG_GEN_C})
  set(LEG_DBC ${LEG_DBC} PARENT_SCOPE)
  set(LEG_GEN_C ${LEG_GEN_C} PARENT_SCOPE)
  # Refresh the committed copies after changing the table: cmake --build <dir> -t proto_update
  add_custom_target(proto_update
                    COMMAND ${CMAKE_COMMAND} -E copy ${LEG_DBC} ${CMAKE_CURRENT_SOURCE_DIR}/legnode.dbc
                    COMMAND ${CMAKE_COMMAND} -E copy ${LEG_GEN_C}
                            ${CMAKE_CURRENT_SOURCE_DIR}/proto_pack_gen.c
                    COMMAND protogen readme ${CMAKE_CURRENT_SOURCE_DIR}/README.md --update
                    DEPENDS ${LEG_DBC} ${LEG_GEN_C}
                    COMMENT "Refreshing proto/legnode.dbc, proto/proto_pack_gen.c and the generated parts of proto/README.md")
endif()
