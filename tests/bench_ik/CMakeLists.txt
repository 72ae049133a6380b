# IK benchmark against Orocos KDL's ChainIkSolverPos_LMA on the same 3-DOF chain and the same
# targets (label bench: prints figures, never fails on one). The only C++ in the project:
# KDL is a C++ library, so the language is enabled here and nowhere else. Not built for the
# boards, nor in the fuzz build (clang-instrumented C would need an instrumented C++ link).
if(CMAKE_CROSSCOMPILING OR LEG_FUZZ)
  return()
endif()
find_package(orocos_kdl QUIET)
find_package(Eigen3 QUIET NO_MODULE)
if(NOT orocos_kdl_FOUND OR NOT Eigen3_FOUND)
  message(STATUS "bench_ik: Orocos KDL or Eigen3 not found (tests/tools/setup-deps installs them); skipped")
  return()
endif()
enable_language(CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
leg_add_test(bench_ik LABELS bench SOURCES bench_ik.cpp LIBS legfw ${orocos_kdl_LIBRARIES} TIMEOUT 600)
target_include_directories(bench_ik SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(bench_ik PRIVATE Eigen3::Eigen)
