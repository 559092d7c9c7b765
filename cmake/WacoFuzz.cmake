# The libFuzzer targets (tests/fuzz, docs/testing.md "Fuzzing").
#
# They need clang (-fsanitize=fuzzer,address,undefined), the main build uses
# GCC, so they live in a build tree of their own, build/fuzz: this same source
# tree configured with clang and -DWACO_FUZZ=ON, which defines the usual
# libraries but builds only the target `waco_fuzz_targets` (the fuzz
# executables and the libraries they link; never the simulator's renderer, the
# runner's mission code, the CLI, tests or benchmarks). The main build
# configures and builds that tree as the ExternalProject `waco_fuzz` when clang
# links libFuzzer (checked at configure time), and registers one ctest test per
# target, `fuzz.<name>` with the label `fuzz`, that runs it for a few seconds on
# a scratch copy of its committed corpus.
#
# Used from two places: the main tree (tests/CMakeLists.txt calls
# waco_add_fuzz_build) and the fuzz tree (CMakeLists.txt calls
# waco_fuzz_compile_flags before any target, then adds tests/fuzz).

# Every fuzz target: tests/fuzz/<name>_fuzz.cpp (the mesh_* ones share
# mesh_fuzz.cpp), with its seed corpus in tests/fuzz/corpus/<name>/.
set(WACO_FUZZ_TARGETS
    scenario_yaml site_yaml task_yaml head_calibration_yaml
    mesh_obj mesh_stl mesh_ply mesh_gltf mesh_ifc ifc_step urdf
    results_check results_report rosbridge_message
    vlp16_packet xbus_stream roboteq_line laser_head_line arm_bridge_frame line_splitter)
# What one ctest run of a target may take: libFuzzer's -max_total_time (after
# the corpus has been run once), memory and the time for one input.
set(WACO_FUZZ_TEST_SECONDS 4)
set(WACO_FUZZ_RSS_LIMIT_MB 2048)
set(WACO_FUZZ_INPUT_TIMEOUT_S 10)

# Targets whose ctest run only replays the corpus (no mutation): fuzzing them
# finds, within seconds, crashes and assertion failures inside Debian's assimp
# 5.2.5 (its PLY triangulation, its IFC importer) that this project cannot fix
# in its own code; their inputs are in tests/fuzz/known_crashes/ (see the README
# there). scripts/fuzz.sh still fuzzes them.
set(WACO_FUZZ_REPLAY_ONLY mesh_ply mesh_ifc)

set(WACO_FUZZ_SANITIZERS "address,undefined")

# Fuzz tree: instrument everything it compiles (coverage for libFuzzer, ASan,
# UBSan stopping at the first report), -O1 with assertions on; link the
# executables with the sanitizer runtimes (libFuzzer itself is linked per target).
macro(waco_fuzz_compile_flags)
  set(_waco_fuzz_flags "-fsanitize=fuzzer-no-link,${WACO_FUZZ_SANITIZERS} -fno-sanitize-recover=undefined -fno-omit-frame-pointer -gline-tables-only")
  string(APPEND CMAKE_CXX_FLAGS " ${_waco_fuzz_flags}")
  string(APPEND CMAKE_C_FLAGS " ${_waco_fuzz_flags}")
  set(CMAKE_CXX_FLAGS_RELEASE "-O1")
  set(CMAKE_C_FLAGS_RELEASE "-O1")
  string(APPEND CMAKE_EXE_LINKER_FLAGS " -fsanitize=${WACO_FUZZ_SANITIZERS}")
endmacro()

# Main tree: whether `clang++` builds and links a libFuzzer target with the
# sanitizers (Debian: clang and libclang-rt-14-dev, scripts/deps.txt).
function(_waco_fuzz_probe cxx out)
  set(dir ${CMAKE_BINARY_DIR}/CMakeFiles/waco_fuzz_probe)
  file(WRITE ${dir}/probe.cpp
       "#include <cstddef>\n#include <cstdint>\nextern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }\n")
  execute_process(COMMAND ${cxx} -fsanitize=fuzzer,${WACO_FUZZ_SANITIZERS} ${dir}/probe.cpp -o ${dir}/probe
                  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
  if(rc EQUAL 0)
    set(${out} ON PARENT_SCOPE)
  else()
    set(${out} OFF PARENT_SCOPE)
  endif()
endfunction()

function(waco_add_fuzz_build)
  find_program(WACO_FUZZ_CXX NAMES clang++-14 clang++)
  find_program(WACO_FUZZ_C NAMES clang-14 clang)
  set(available OFF)
  if(WACO_FUZZ_CXX AND WACO_FUZZ_C)
    _waco_fuzz_probe(${WACO_FUZZ_CXX} available)
  endif()
  option(WACO_BUILD_FUZZ "Build the libFuzzer targets in build/fuzz and test them (label fuzz)" ${available})
  if(NOT WACO_BUILD_FUZZ)
    message(STATUS "waco: no fuzz targets (clang++ with libFuzzer not found; scripts/deps.txt installs it)")
    return()
  endif()
  if(NOT available)
    message(FATAL_ERROR "WACO_BUILD_FUZZ is ON but ${WACO_FUZZ_CXX} cannot link -fsanitize=fuzzer (install clang and libclang-rt-14-dev)")
  endif()
  message(STATUS "waco: fuzz targets in ${CMAKE_BINARY_DIR}/fuzz with ${WACO_FUZZ_CXX}")

  include(ExternalProject)
  set(fuzz_dir ${CMAKE_BINARY_DIR}/fuzz)
  if(CMAKE_GENERATOR MATCHES "Makefiles")
    set(build_command "$(MAKE)" waco_fuzz_targets)   # shares the outer make's jobs
  else()
    set(build_command ${CMAKE_COMMAND} --build ${fuzz_dir} --target waco_fuzz_targets)
  endif()
  ExternalProject_Add(waco_fuzz
    SOURCE_DIR ${WACO_SOURCE_DIR}
    BINARY_DIR ${fuzz_dir}
    CMAKE_ARGS -DWACO_FUZZ=ON -DWACO_BUILD_TESTS=OFF -DWACO_BUILD_BENCHMARKS=OFF -DCMAKE_BUILD_TYPE=Release
               -DCMAKE_CXX_COMPILER=${WACO_FUZZ_CXX} -DCMAKE_C_COMPILER=${WACO_FUZZ_C}
    BUILD_COMMAND ${build_command}
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON
    STEP_TARGETS build)

  foreach(name IN LISTS WACO_FUZZ_TARGETS)
    set(seconds ${WACO_FUZZ_TEST_SECONDS})
    if(name IN_LIST WACO_FUZZ_REPLAY_ONLY)
      set(seconds 0)   # run_target.sh: each corpus input once
    endif()
    add_test(NAME fuzz.${name}
             COMMAND ${WACO_SOURCE_DIR}/tests/fuzz/run_target.sh ${fuzz_dir}/tests/fuzz/fuzz_${name}
                     ${WACO_SOURCE_DIR}/tests/fuzz/corpus/${name} ${fuzz_dir}/runs/${name}
                     ${seconds} ${WACO_FUZZ_RSS_LIMIT_MB} ${WACO_FUZZ_INPUT_TIMEOUT_S})
    set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 120)
  endforeach()
endfunction()
