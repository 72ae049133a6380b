# legreplay: one node replayed from a candump log. legreplaycore is shared with the tests.
# Built once the node core (firmware/node*.c) is there.
file(GLOB LEG_NODE_SOURCES ${PROJECT_SOURCE_DIR}/firmware/node*.c)
if(NOT LEG_NODE_SOURCES)
  return()
endif()
add_library(legreplaycore STATIC replay_run.c)
target_include_directories(legreplaycore PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(legreplaycore PUBLIC legsimcommon legfw leghal_replay leghal_sim legproto_host)

add_executable(legreplay legreplay.c)
target_link_libraries(legreplay PRIVATE legreplaycore)
target_compile_definitions(legreplay PRIVATE LEG_VERSION="${PROJECT_VERSION}")
