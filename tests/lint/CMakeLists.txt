# Quality gates, run as tests of the host preset (label lint). Each fails on one finding.
if(CMAKE_CROSSCOMPILING OR NOT LEG_LINT)
  return()
endif()
set(tools ${PROJECT_SOURCE_DIR}/tests/tools)
# The protocol library runs on the boards too, so it is held to the same rule.
set(LEG_PURE_LIBS "")
get_target_property(proto_type legproto TYPE)
if(proto_type STREQUAL "STATIC_LIBRARY")
  set(LEG_PURE_LIBS $<TARGET_FILE:legproto>)
endif()
add_test(NAME lint.format COMMAND ${tools}/check-format ${PROJECT_SOURCE_DIR})
add_test(NAME lint.clang-tidy
         COMMAND ${tools}/check-tidy ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
add_test(NAME lint.cppcheck COMMAND ${tools}/check-cppcheck ${PROJECT_SOURCE_DIR})
add_test(NAME lint.firmware-purity
         COMMAND ${tools}/check-purity ${PROJECT_SOURCE_DIR} $<TARGET_FILE:legfw>
                 ${LEG_PURE_LIBS})
set_tests_properties(lint.format lint.clang-tidy lint.cppcheck lint.firmware-purity
                     PROPERTIES LABELS lint TIMEOUT 900)
