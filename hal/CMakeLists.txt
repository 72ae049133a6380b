# The HAL interface (headers in this folder) and one subfolder per port.
add_library(leghal INTERFACE)
target_include_directories(leghal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

if(CMAKE_CROSSCOMPILING)
  set(LEG_PORTS mps2 stm32g4)
else()
  set(LEG_PORTS sim linux replay)
endif()
foreach(port IN LISTS LEG_PORTS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${port}/CMakeLists.txt)
    add_subdirectory(${port})
  endif()
endforeach()
