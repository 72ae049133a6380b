add_executable(gaitplot gaitplot.c)
target_link_libraries(gaitplot PRIVATE legsimcommon legfw legproto_host)
target_compile_definitions(gaitplot PRIVATE LEG_VERSION="${PROJECT_VERSION}")
