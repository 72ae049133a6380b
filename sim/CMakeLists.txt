# Host tools. Each tool folder adds its own executables.
file(GLOB LEG_SIM_DIRS CONFIGURE_DEPENDS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT LEG_SIM_DIRS)
foreach(dir IN LISTS LEG_SIM_DIRS)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
