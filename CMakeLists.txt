cmake_minimum_required(VERSION 3.22)
project(waco_twin VERSION 0.1.0 LANGUAGES C CXX)

# One build directory, -O2, ccache when present (see README).
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(WACO_BUILD_TESTS "Build unit and scenario tests" ON)
option(WACO_BUILD_BENCHMARKS "Build Google Benchmark targets" ON)
# A libFuzzer tree (clang, build/fuzz): the main build configures one through
# cmake/WacoFuzz.cmake; it builds only the fuzz targets and what they link.
option(WACO_FUZZ "Configure this tree for the libFuzzer targets only (clang; cmake/WacoFuzz.cmake)" OFF)
if(WACO_FUZZ)
  include(cmake/WacoFuzz.cmake)
  waco_fuzz_compile_flags()
endif()

include(cmake/WacoDependencies.cmake)
include(cmake/WacoHelpers.cmake)

# The source tree: the data lookup's last resort (common/data_path.hpp) and the
# tests' fixtures. Installed binaries find their data under share/waco-twin.
set(WACO_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
# The commit in results.json: computed at every build (a configure-time value
# goes stale with the next commit), see cmake/WacoGitRev.cmake.
set(WACO_GIT_REV_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/waco/git_rev.h)
add_custom_target(waco_git_rev ALL
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}
          -DOUT=${WACO_GIT_REV_HEADER} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/WacoGitRev.cmake
  BYPRODUCTS ${WACO_GIT_REV_HEADER}
  COMMENT "Recording the git revision")

add_subdirectory(common)
add_subdirectory(hal_iface)
add_subdirectory(stack)
add_subdirectory(sim)
add_subdirectory(drivers)
add_subdirectory(render)
add_subdirectory(logging)
# Simulated data for the tests and the benchmarks (sim_sweeps): above sim and the
# stack, below apps.
add_subdirectory(tests/support)
add_subdirectory(apps)
if(WACO_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(WACO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

include(cmake/WacoLayering.cmake)
waco_check_layering()

# `cmake --install build --prefix P`: P/bin/waco and the data it reads under
# P/share/waco-twin, laid out as in the source tree (common/data_path.hpp finds it
# from the binary's location; WACO_DATA_DIR overrides).
install(TARGETS waco RUNTIME DESTINATION bin)
install(DIRECTORY robot_models scenes scenarios DESTINATION share/waco-twin)
install(FILES stack/mpc/config/mpc.yaml DESTINATION share/waco-twin/stack/mpc/config)
install(FILES stack/control/config/control.yaml DESTINATION share/waco-twin/stack/control/config)
install(FILES README.md DESTINATION share/doc/waco-twin)
install(DIRECTORY docs/ DESTINATION share/doc/waco-twin)
