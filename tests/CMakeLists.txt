# Test registration. Every test is a cmocka program run by ctest with one or more labels:
# unit, property, replay, vcan, target, fuzz, bench (and lint, corpus for the gates).
#
# leg_add_test(<name> [TARGET] LABELS <label>... SOURCES <file>... [LIBS <lib>...]
#              [ARGS <arg>...] [TIMEOUT <seconds>])
#   TARGET: the same sources are also cross-compiled for Cortex-M4F and run under qemu in
#   the cortex-m4 preset (label "target" there); such tests use only the cmocka subset that
#   the target runtime provides (see hal/mps2/README.md) and scale their iteration counts by
#   LEG_TEST_SCALE.
if(NOT CMAKE_CROSSCOMPILING)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)
endif()

function(leg_add_test name)
  cmake_parse_arguments(T "TARGET" "TIMEOUT" "LABELS;SOURCES;LIBS;ARGS" ${ARGN})
  if(CMAKE_CROSSCOMPILING)
    if(NOT T_TARGET OR NOT TARGET leg_target_runtime)
      return()
    endif()
    add_executable(${name} ${T_SOURCES})
    target_link_libraries(${name} PRIVATE ${T_LIBS} leg_target_runtime)
    add_test(NAME ${name} COMMAND ${LEG_TARGET_RUNNER} $<TARGET_FILE:${name}> ${T_ARGS})
    set(labels target)
    if("bench" IN_LIST T_LABELS)
      list(APPEND labels bench)
    endif()
  else()
    add_executable(${name} ${T_SOURCES})
    target_link_libraries(${name} PRIVATE ${T_LIBS} PkgConfig::CMOCKA)
    add_test(NAME ${name} COMMAND ${name} ${T_ARGS})
    set(labels ${T_LABELS})
  endif()
  target_compile_definitions(${name} PRIVATE LEG_TEST_SCALE=${LEG_TEST_SCALE})
  set_tests_properties(${name} PROPERTIES LABELS "${labels}")
  if(T_TIMEOUT)
    set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT})
  endif()
endfunction()

file(GLOB LEG_TEST_DIRS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
list(SORT LEG_TEST_DIRS)
foreach(file IN LISTS LEG_TEST_DIRS)
  get_filename_component(dir ${file} DIRECTORY)
  add_subdirectory(${dir})
endforeach()
