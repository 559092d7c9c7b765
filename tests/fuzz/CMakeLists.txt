# The libFuzzer targets, in the fuzz tree only (WACO_FUZZ=ON, clang; see
# cmake/WacoFuzz.cmake). Each is fuzz_<name> from <name>_fuzz.cpp; `waco_fuzz_targets`
# builds them all and, through their links, only the libraries they need.

add_library(fuzz_support STATIC fuzz_support.cpp)
target_include_directories(fuzz_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(fuzz_support PUBLIC WACO_SOURCE_DIR="${WACO_SOURCE_DIR}")

# The loaders of `waco check`, `waco report` and the scenario, taken from the
# runner's sources without the rest of the runner (missions, hil, rendering).
set(_runner ${WACO_SOURCE_DIR}/apps/runner)
add_library(fuzz_runner_results STATIC
  ${_runner}/src/check.cpp ${_runner}/src/input_file.cpp ${_runner}/src/report.cpp
  ${_runner}/src/report/results_reader.cpp ${_runner}/src/report/svg.cpp ${_runner}/src/report/sections.cpp
  ${_runner}/src/report/text.cpp)
target_include_directories(fuzz_runner_results PUBLIC ${_runner}/include PRIVATE ${_runner}/src)
target_link_libraries(fuzz_runner_results PUBLIC waco_common nlohmann_json::nlohmann_json)

add_library(fuzz_runner_scenario STATIC
  ${_runner}/src/scenario.cpp ${_runner}/src/scripted_driver.cpp ${_runner}/src/operator_link.cpp)
target_include_directories(fuzz_runner_scenario PUBLIC ${_runner}/include PRIVATE ${_runner}/src)
target_link_libraries(fuzz_runner_scenario PUBLIC waco_sim waco_manager waco_mpc waco_control waco_estimation
                      waco_task_interface waco_rosbridge waco_planning waco_mcap fuzz_runner_results
                      nlohmann_json::nlohmann_json)

# fuzz_<name>(SOURCE file DEPS ...): one libFuzzer executable.
function(waco_fuzz_target name)
  cmake_parse_arguments(ARG "" "SOURCE" "DEPS;DEFINES" ${ARGN})
  if(NOT ARG_SOURCE)
    set(ARG_SOURCE ${name}_fuzz.cpp)
  endif()
  add_executable(fuzz_${name} ${ARG_SOURCE})
  target_link_libraries(fuzz_${name} PRIVATE fuzz_support ${ARG_DEPS})
  target_compile_definitions(fuzz_${name} PRIVATE ${ARG_DEFINES})
  target_compile_options(fuzz_${name} PRIVATE -Wall -Wextra)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(waco_fuzz_targets fuzz_${name})
endfunction()

add_custom_target(waco_fuzz_targets)
waco_fuzz_target(scenario_yaml DEPS fuzz_runner_scenario)
waco_fuzz_target(site_yaml DEPS waco_sim)
waco_fuzz_target(task_yaml DEPS waco_task_interface)
waco_fuzz_target(head_calibration_yaml DEPS waco_fine_localization)
foreach(format obj stl ply gltf ifc)
  waco_fuzz_target(mesh_${format} SOURCE mesh_fuzz.cpp DEPS waco_common DEFINES WACO_FUZZ_MESH_EXT="${format}")
endforeach()
waco_fuzz_target(ifc_step DEPS waco_common)
waco_fuzz_target(urdf DEPS waco_common)
waco_fuzz_target(results_check DEPS fuzz_runner_results)
waco_fuzz_target(results_report DEPS fuzz_runner_results)
waco_fuzz_target(rosbridge_message DEPS waco_rosbridge waco_rosbridge_websocketpp)
target_include_directories(fuzz_rosbridge_message PRIVATE ${WACO_SOURCE_DIR}/stack/rosbridge/src)
waco_fuzz_target(vlp16_packet DEPS waco_drivers_vlp16)
waco_fuzz_target(xbus_stream DEPS waco_drivers_xsens)
waco_fuzz_target(roboteq_line DEPS waco_drivers_roboteq)
waco_fuzz_target(laser_head_line DEPS waco_drivers_laser_head)
waco_fuzz_target(arm_bridge_frame DEPS waco_drivers_arm_bridge)
waco_fuzz_target(line_splitter DEPS waco_drivers_common)

# Every target in WACO_FUZZ_TARGETS (cmake/WacoFuzz.cmake) is defined here.
foreach(name IN LISTS WACO_FUZZ_TARGETS)
  if(NOT TARGET fuzz_${name})
    message(FATAL_ERROR "tests/fuzz: WACO_FUZZ_TARGETS lists ${name}, but there is no fuzz_${name}")
  endif()
endforeach()
