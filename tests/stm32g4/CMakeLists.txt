# The register-free parts of the STM32G4 port (bit timing, filters, servo map, parameter
# store), tested on the host and, being pure C, on the Cortex-M4F under qemu as well.
set(G4 ${PROJECT_SOURCE_DIR}/hal/stm32g4)
foreach(t IN ITEMS fdcan_config servo_map pstore)
  leg_add_test(test_g4_${t} TARGET LABELS unit SOURCES test_g4_${t}.c ${G4}/${t}.c
               LIBS leghal legproto)
  target_include_directories(test_g4_${t} PRIVATE ${G4})
  if(NOT CMAKE_CROSSCOMPILING)
    target_link_libraries(test_g4_${t} PRIVATE m)
  endif()
endforeach()
