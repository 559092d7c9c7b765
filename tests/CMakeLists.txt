# Tests mirror the module tree: tests/<module>/... for <module>/...
# Each test links the module it tests, what is below it, and the test support
# (tests/support: waco_test_support, waco_sim_fixtures); never apps/, unless it
# tests apps/ (cmake/WacoLayering.cmake checks this).
include(GoogleTest)
# A run's run.mcap holds every LiDAR sweep (about 280 MB per simulated minute,
# docs/logs.md), so the regression runs record none (WACO_TEST_NO_LOG) unless
# a test reads the log (KEEP_LOG of waco_scenario_test): the suite leaves 0.75 GB, not 26.
set(WACO_TEST_NO_LOG --set record.mcap=false)

waco_test(test_sim
  SOURCES sim/site_test.cpp sim/as_built_test.cpp sim/collision_pieces_test.cpp sim/sim_robot_test.cpp sim/vlp16_test.cpp sim/laser_distance_test.cpp sim/sensor_models_test.cpp
  DEPS waco_sim waco_test_support)

waco_test(test_robot_models
  SOURCES robot_models/urdf_mjcf_agreement_test.cpp
  DEPS waco_sim waco_control waco_test_support)

waco_test(test_common
  SOURCES common/config_test.cpp common/building_model_test.cpp common/ray_caster_test.cpp common/stats_test.cpp
          common/posix_io_test.cpp common/ifc_file_test.cpp common/geometry_test.cpp common/io_test.cpp
          common/json_depth_test.cpp common/profile_test.cpp
          common/thread_priority_test.cpp
  DEPS waco_common waco_test_support)

waco_test(test_concurrency
  SOURCES concurrency/background_worker_test.cpp
  DEPS waco_concurrency)

waco_test(test_hal_iface
  SOURCES hal_iface/mock_robot_test.cpp
  DEPS waco_hal_iface)

waco_test(test_render
  SOURCES render/offscreen_test.cpp
  DEPS waco_render waco_sim waco_test_support PNG::PNG)

waco_test(test_localization
  SOURCES localization/icp_test.cpp
  DEPS waco_localization waco_sim waco_test_support)

waco_test(test_estimation
  SOURCES estimation/factors_test.cpp estimation/mhe_test.cpp estimation/sensor_checks_test.cpp
          estimation/estimator_health_test.cpp
  DEPS waco_estimation waco_sim waco_test_support)

# Per-module test lists (tests/<module>/CMakeLists.txt) are included when present.
foreach(module planning mpc control arm_motion fine_localization task_interface manager rosbridge
               mcap foxglove live replay tune)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
  endif()
endforeach()

# The drivers (tests/drivers/<device>/CMakeLists.txt) and the device emulator
# (tests/emulator/*.cmake) register their tests by existing.
file(GLOB _driver_test_lists ${CMAKE_CURRENT_SOURCE_DIR}/drivers/*/CMakeLists.txt)
file(GLOB _emulator_test_lists ${CMAKE_CURRENT_SOURCE_DIR}/emulator/*.cmake)
foreach(list IN LISTS _driver_test_lists _emulator_test_lists)
  include(${list})
endforeach()

waco_test(test_apps
  SOURCES apps/scenario_test.cpp apps/determinism_test.cpp apps/report_test.cpp apps/operator_link_test.cpp
          apps/bench_mpc_test.cpp apps/realtime_test.cpp apps/site_info_test.cpp apps/hal_recording_test.cpp
  DEPS waco_runner waco_test_support waco_rosbridge_websocketpp)

# The command line: errors name file, field and value, with a non-zero exit.
set(WACO_CLI $<TARGET_FILE:waco>)
set(EXPECT ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh)
add_test(NAME cli.bad_scenario_is_named
  COMMAND ${EXPECT} 2 "bad_scenario.yaml:6: driver\\[1\\].*'fly'" ${WACO_CLI} run ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_scenario.yaml --out ${CMAKE_BINARY_DIR}/test_out/bad)
add_test(NAME cli.missing_scenario_file
  COMMAND ${EXPECT} 2 "does not exist" ${WACO_CLI} run /no/such/scenario.yaml --out ${CMAKE_BINARY_DIR}/test_out/none)
# The bad-input corpus (issue #23): one test per case, bad_input.<name>.
add_subdirectory(bad_inputs)
# `waco site info` (issue #22): every element of the IFC house with its name and kind.
add_test(NAME cli.site_info_json
  COMMAND ${EXPECT} 0 "\"name\": \"Tür Küche\"" ${WACO_CLI} site info ${WACO_SOURCE_DIR}/scenes/house/site.yaml --json)
add_test(NAME cli.site_info_names_a_missing_component
  COMMAND ${EXPECT} 2 "bad_site.yaml:[0-9]+: component_materials.Fenster X: no component named" ${WACO_CLI} site info ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_site.yaml)
add_test(NAME cli.validate_house
  COMMAND ${EXPECT} 0 "ok .*storey Erdgeschoss" ${WACO_CLI} validate ${WACO_SOURCE_DIR}/scenarios/house_door_open.yaml)
add_test(NAME cli.emulate_serves_for_its_duration
  COMMAND ${EXPECT} 0 "\"emulator\":.*\"end_reason\":\"duration\".*\"vlp16_packets\":[1-9]"
          ${WACO_CLI} emulate ${WACO_SOURCE_DIR}/scenarios/e2e_short.yaml --free-run --duration 0.5 -q
          --vlp16-udp 127.0.0.1:2399 --vlp16-position-udp 127.0.0.1:2398 --arm-state-udp 127.0.0.1:2397 --arm-cmd-udp 127.0.0.1:0 --truth-tcp 127.0.0.1:0)
add_test(NAME cli.sigterm_ends_a_lockstep_run_with_its_results
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/interrupt.sh ${WACO_CLI} ${CMAKE_BINARY_DIR}/test_out/interrupted_sim
          ${WACO_SOURCE_DIR}/scenarios/paper_experiment.yaml --no-render)
# Issue #23, nothing written is lost: a mission killed with SIGKILL leaves --out
# untouched and its flushed logs and task journal in --out.partial; --resume
# runs the remaining tasks (tests/cli/kill_and_resume.sh).
add_test(NAME cli.killed_mission_resumes_its_remaining_tasks
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/kill_and_resume.sh ${WACO_CLI} ${CMAKE_BINARY_DIR}/test_out/kill_and_resume
          ${WACO_SOURCE_DIR}/scenarios/reference/resume_after_kill.json
          ${WACO_SOURCE_DIR}/scenarios/navigation_random_goals.yaml --no-render
          --set random_goals.count=3 --set stack.localization=truth ${WACO_TEST_NO_LOG})
set_tests_properties(cli.killed_mission_resumes_its_remaining_tasks PROPERTIES TIMEOUT 600)
# --out must be a folder `waco run` may replace: never a file, never a folder
# of something else.
add_test(NAME cli.out_that_is_a_file_is_refused
  COMMAND ${EXPECT} 2 "--out .*/CMakeLists.txt: exists and is not a folder"
          ${WACO_CLI} run ${WACO_SOURCE_DIR}/scenarios/smoke.yaml --no-render --out ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt)
add_test(NAME cli.out_that_holds_no_run_is_refused
  COMMAND ${EXPECT} 2 "--out .*/tests/cli: is a folder that holds no waco run .*refusing to replace it"
          ${WACO_CLI} run ${WACO_SOURCE_DIR}/scenarios/smoke.yaml --no-render --out ${CMAKE_CURRENT_SOURCE_DIR}/cli)
# A start pose inside a wall is refused by validate and by run, by name.
add_test(NAME cli.validate_refuses_a_start_inside_a_wall
  COMMAND ${EXPECT} 2 "start_in_wall.yaml: start: the pose \\(3.000, 0.050\\) m, heading 0.0 deg, puts the robot's base_link into the world's w_wall_A"
          ${WACO_CLI} validate ${CMAKE_CURRENT_SOURCE_DIR}/data/start_in_wall.yaml)
add_test(NAME cli.run_refuses_a_start_inside_a_wall
  COMMAND ${EXPECT} 2 "start_in_wall.yaml: start: the pose .* into the world's w_wall_A.*mm deep"
          ${WACO_CLI} run ${CMAKE_CURRENT_SOURCE_DIR}/data/start_in_wall.yaml --no-render --out ${CMAKE_BINARY_DIR}/test_out/start_in_wall)
add_test(NAME cli.sigterm_ends_a_hil_run_with_its_results
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/interrupt.sh ${WACO_CLI} ${CMAKE_BINARY_DIR}/test_out/interrupted_hil
          ${WACO_SOURCE_DIR}/scenarios/e2e_short.yaml --no-render --robot hil)
set_tests_properties(cli.sigterm_ends_a_hil_run_with_its_results PROPERTIES LABELS hil RUN_SERIAL TRUE)
add_test(NAME cli.hil_cut_is_named
  COMMAND ${EXPECT} 2 "--cut 'radar@3'.*DEVICE one of imu, base, lidar" ${WACO_CLI} run ${WACO_SOURCE_DIR}/scenarios/e2e_short.yaml
          --robot hil --hil-cut radar@3 --out ${CMAKE_BINARY_DIR}/test_out/bad_cut)
add_test(NAME cli.bench_hil_json
  COMMAND ${EXPECT} 0 "\"latency_ms_p99\":.*\"mtdata2_decode_us\":.*\"packets_lost\":.*\"vlp16_packet_decode_us\":" ${WACO_CLI} bench hil --json --sim-seconds 2)
add_test(NAME cli.bench_localization_json
  COMMAND ${EXPECT} 0 "\"icp_ms_median\":.*\"mhe_update_ms_median\":" ${WACO_CLI} bench localization --json --sim-seconds 1)
add_test(NAME cli.bench_hal_json
  COMMAND ${EXPECT} 0 "\"hal_beams\":18.*\"hal_solve_ms_median\":" ${WACO_CLI} bench hal --json)
add_test(NAME cli.bench_planning_json
  COMMAND ${EXPECT} 0 "\"map_update_ms_mean\":.*\"rrtstar_first_solution_ms_median\":" ${WACO_CLI} bench planning --json --queries 3)
add_test(NAME cli.bench_mpc_json
  COMMAND ${EXPECT} 0 "solve" ${WACO_CLI} bench mpc --json --sim-seconds 2 --ipopt-samples 1)
add_test(NAME cli.bench_sim_json
  COMMAND ${EXPECT} 0 "\"real_time_factor\":.*\"vlp16_revolution_ms\":" ${WACO_CLI} bench sim --json --sim-seconds 2)
# An installed prefix runs without the source tree (install rules, common::DataPath).
add_test(NAME cli.install_runs_from_its_prefix
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/install_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/test_out/install)
set_tests_properties(cli.install_runs_from_its_prefix PROPERTIES TIMEOUT 300)
# The reference checker refuses malformed references with exit 2 (a check without
# a condition, a tolerance as wide as its value without tol_why).
add_test(NAME cli.check_refuses_a_check_without_condition
  COMMAND ${EXPECT} 2 "checks\\[1\\] \\(status\\): the check has no condition"
          ${WACO_CLI} check ${CMAKE_CURRENT_SOURCE_DIR}/data/check/results.json -r ${CMAKE_CURRENT_SOURCE_DIR}/data/check/no_condition.json)
add_test(NAME cli.check_refuses_a_tolerance_wider_than_its_value
  COMMAND ${EXPECT} 2 "tol 0.5 is as wide as the value 0.25"
          ${WACO_CLI} check ${CMAKE_CURRENT_SOURCE_DIR}/data/check/results.json -r ${CMAKE_CURRENT_SOURCE_DIR}/data/check/wide_tol.json)
add_test(NAME cli.check_passes_and_fails_by_its_conditions
  COMMAND ${EXPECT} 4 "FAIL value = 0.25, expected 0.3 \\+- 0.01"
          ${WACO_CLI} check ${CMAKE_CURRENT_SOURCE_DIR}/data/check/results.json -r ${CMAKE_CURRENT_SOURCE_DIR}/data/check/fails.json)
# A JSON file nested 100,000 levels deep (written at test time by DEEP_JSON, into
# $0) is refused with its name and the depth limit instead of overflowing the
# stack: exit 1 as results, 2 (configuration) as the reference.
set(DEEP_JSON "{ printf '%100000s' | tr ' ' '['; printf '%100000s' | tr ' ' ']'; } > \"$0\" && exec \"$@\"")
add_test(NAME cli.check_refuses_deeply_nested_results
  COMMAND sh -c "${DEEP_JSON}" ${CMAKE_BINARY_DIR}/test_out/deep_results.json
          ${EXPECT} 1 "deep_results.json: line 1, byte 128: JSON nested deeper than 128 levels"
          ${WACO_CLI} check ${CMAKE_BINARY_DIR}/test_out/deep_results.json -r ${CMAKE_CURRENT_SOURCE_DIR}/data/check/fails.json)
add_test(NAME cli.check_refuses_a_deeply_nested_reference
  COMMAND sh -c "${DEEP_JSON}" ${CMAKE_BINARY_DIR}/test_out/deep_reference.json
          ${EXPECT} 2 "configuration error: .*deep_reference.json: line 1, byte 128: JSON nested deeper than 128 levels"
          ${WACO_CLI} check ${CMAKE_CURRENT_SOURCE_DIR}/data/check/results.json -r ${CMAKE_BINARY_DIR}/test_out/deep_reference.json)
# The layering check fails configuration when a forbidden link is added.
add_test(NAME layering.rejects_a_forbidden_link
  COMMAND ${EXPECT} 1 "waco_sim \\(sim\\) links waco_planning \\(stack\\)"
          ${CMAKE_COMMAND} -S ${WACO_SOURCE_DIR} -B ${CMAKE_BINARY_DIR}/test_out/layering -DWACO_BUILD_TESTS=OFF
          -DWACO_LAYERING_INJECT=waco_sim:waco_planning)
set_tests_properties(layering.rejects_a_forbidden_link PROPERTIES TIMEOUT 300)
# The run report: `waco report` on a committed fixture, rendered by headless
# Chromium; the screenshot must exist and not be blank (tests/apps/report_browser_test.sh).
add_test(NAME cli.report_missing_results
  COMMAND ${EXPECT} 1 "results.json: cannot open" ${WACO_CLI} report ${CMAKE_CURRENT_SOURCE_DIR}/data)
add_test(NAME cli.report_browser_screenshot
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/apps/report_browser_test.sh ${WACO_CLI}
          ${CMAKE_CURRENT_SOURCE_DIR}/data/report_fixture ${CMAKE_BINARY_DIR}/test_out/report_browser)
set_tests_properties(cli.report_browser_screenshot PROPERTIES TIMEOUT 180)

# Scenario regression: run the scenario headless, then compare its metrics with
# the committed reference (scenarios/reference/, see docs/testing.md).
# waco_scenario_test(<test name> [SCENARIO file stem] [ARGS waco run args...]
#                    [LABELS ...] [TIMEOUT s] [KEEP_LOG]): the reference is
# scenarios/reference/<test name>.json; SCENARIO defaults to the test name.
function(waco_scenario_test name)
  cmake_parse_arguments(ARG "KEEP_LOG" "SCENARIO;TIMEOUT" "ARGS;LABELS" ${ARGN})
  if(NOT ARG_KEEP_LOG)
    list(APPEND ARG_ARGS ${WACO_TEST_NO_LOG})
  endif()
  if(NOT ARG_SCENARIO)
    set(ARG_SCENARIO ${name})
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 900)
  endif()
  add_test(NAME scenario.${name}.run
    COMMAND ${WACO_CLI} run ${WACO_SOURCE_DIR}/scenarios/${ARG_SCENARIO}.yaml --out ${CMAKE_BINARY_DIR}/test_out/${name} -q ${ARG_ARGS})
  add_test(NAME scenario.${name}.check
    COMMAND ${WACO_CLI} check ${CMAKE_BINARY_DIR}/test_out/${name}/results.json
            -r ${WACO_SOURCE_DIR}/scenarios/reference/${name}.json)
  set_tests_properties(scenario.${name}.run PROPERTIES FIXTURES_SETUP ${name}_run TIMEOUT ${ARG_TIMEOUT}
                       LABELS "${ARG_LABELS}")
  set_tests_properties(scenario.${name}.check PROPERTIES FIXTURES_REQUIRED ${name}_run LABELS "${ARG_LABELS}")
endfunction()
waco_scenario_test(smoke)
waco_scenario_test(estimation_drive)
waco_scenario_test(hal_pattern)
waco_scenario_test(hal_calibration_distances)
waco_scenario_test(mpc_reach_wall)
waco_scenario_test(e2e_short KEEP_LOG)   # its run.mcap: scenario.e2e_short.mcap
waco_scenario_test(navigation_dynamic_obstacle)
waco_scenario_test(navigation_no_model)
waco_scenario_test(navigation_random_goals)
# Sensor faults (issue #23, docs/faults.md): each ends in a recovery the results name.
waco_scenario_test(fault_lidar_blackout)
waco_scenario_test(fault_imu_spikes)
waco_scenario_test(fault_encoder_stuck)
# Issue #22: the two-storey IFC house, through its open door (ending at heading
# 180 deg), and the same mission with the door closed (fails naming the door).
waco_scenario_test(house_door_open TIMEOUT 300)
waco_scenario_test(house_upper_floor TIMEOUT 300)
add_test(NAME scenario.house_door_closed.run   # a failed task: exit code 3, by design
  COMMAND ${EXPECT} 3 ", tasks_failed; results in" ${WACO_CLI} run ${WACO_SOURCE_DIR}/scenarios/house_door_closed.yaml
          --out ${CMAKE_BINARY_DIR}/test_out/house_door_closed ${WACO_TEST_NO_LOG})
add_test(NAME scenario.house_door_closed.check
  COMMAND ${WACO_CLI} check ${CMAKE_BINARY_DIR}/test_out/house_door_closed/results.json
          -r ${WACO_SOURCE_DIR}/scenarios/reference/house_door_closed.json)
set_tests_properties(scenario.house_door_closed.run PROPERTIES FIXTURES_SETUP house_door_closed_run TIMEOUT 300)
set_tests_properties(scenario.house_door_closed.check PROPERTIES FIXTURES_REQUIRED house_door_closed_run)
# Fault scenarios (issue #23, docs/faults.md): each ends in a named safe stop
# (exit code 3 with its status), its reference checks how: the detection, the
# base and arm at rest from ground truth, no contact, no dot from a bad pose.
foreach(fault "estop;estop" "arm_torque;arm_fault" "laser_no_return;tasks_failed" "device_lost;device_lost"
              "path_blocked;tasks_failed")
  list(GET fault 0 name)
  list(GET fault 1 status)
  add_test(NAME scenario.fault_${name}.run
    COMMAND ${EXPECT} 3 ", ${status}; results in" ${WACO_CLI} run ${WACO_SOURCE_DIR}/scenarios/fault_${name}.yaml
            --out ${CMAKE_BINARY_DIR}/test_out/fault_${name} ${WACO_TEST_NO_LOG})
  add_test(NAME scenario.fault_${name}.check
    COMMAND ${WACO_CLI} check ${CMAKE_BINARY_DIR}/test_out/fault_${name}/results.json
            -r ${WACO_SOURCE_DIR}/scenarios/reference/fault_${name}.json)
  set_tests_properties(scenario.fault_${name}.run PROPERTIES FIXTURES_SETUP fault_${name}_run TIMEOUT 300)
  set_tests_properties(scenario.fault_${name}.check PROPERTIES FIXTURES_REQUIRED fault_${name}_run)
endforeach()
# The process killed mid-run: SIGTERM after 4 s of wall time (tests/cli/interrupt.sh),
# then the partial results against their reference.
add_test(NAME scenario.fault_killed.run
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/interrupt.sh ${WACO_CLI} ${CMAKE_BINARY_DIR}/test_out/fault_killed
          ${WACO_SOURCE_DIR}/scenarios/fault_killed.yaml --no-render ${WACO_TEST_NO_LOG})
add_test(NAME scenario.fault_killed.check
  COMMAND ${WACO_CLI} check ${CMAKE_BINARY_DIR}/test_out/fault_killed/results.json
          -r ${WACO_SOURCE_DIR}/scenarios/reference/fault_killed.json)
set_tests_properties(scenario.fault_killed.run PROPERTIES FIXTURES_SETUP fault_killed_run TIMEOUT 120)
set_tests_properties(scenario.fault_killed.check PROPERTIES FIXTURES_REQUIRED fault_killed_run)
# Hardware-in-the-loop (issue #21, docs/hil.md): the same e2e_short mission with
# the drivers against the device emulator (a child process) in real time, about
# two minutes of wall time; and two link losses: the LiDAR stream cut at 20 s,
# and the emulator killed at 15 s. Each must end in a named safe stop.
# The hil runs are real time: each runs alone (RUN_SERIAL), as on a test bench,
# not beside another job of the suite on the 2 cores.
waco_scenario_test(e2e_short_hil SCENARIO e2e_short ARGS --robot hil --no-render TIMEOUT 400 LABELS hil)
set_tests_properties(scenario.e2e_short_hil.run PROPERTIES RUN_SERIAL TRUE)
foreach(loss "lidar_cut;--hil-cut;lidar@20;device_lost" "emulator_crash;--hil-crash-at;15;link_lost")
  list(GET loss 0 name)
  list(GET loss 1 flag)
  list(GET loss 2 value)
  list(GET loss 3 status)
  add_test(NAME scenario.hil_${name}.run
    COMMAND ${EXPECT} 3 ", ${status}; results in" ${WACO_CLI} run ${WACO_SOURCE_DIR}/scenarios/e2e_short.yaml
            --robot hil --no-render ${flag} ${value} --out ${CMAKE_BINARY_DIR}/test_out/hil_${name} ${WACO_TEST_NO_LOG})
  add_test(NAME scenario.hil_${name}.check
    COMMAND ${WACO_CLI} check ${CMAKE_BINARY_DIR}/test_out/hil_${name}/results.json
            -r ${WACO_SOURCE_DIR}/scenarios/reference/hil_${name}.json)
  set_tests_properties(scenario.hil_${name}.run PROPERTIES FIXTURES_SETUP hil_${name}_run TIMEOUT 300 LABELS hil
                       RUN_SERIAL TRUE)
  set_tests_properties(scenario.hil_${name}.check PROPERTIES FIXTURES_REQUIRED hil_${name}_run LABELS hil)
endforeach()

# --robot hardware: the drivers configured by a `hardware:` section, against an
# emulator started by hand on fixed endpoints (ports 2381-2385).
add_test(NAME scenario.hardware_against_emulator.run
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/hardware_against_emulator.sh ${WACO_CLI}
          ${WACO_SOURCE_DIR}/scenarios/e2e_short.yaml ${CMAKE_BINARY_DIR}/test_out/hardware_against_emulator)
add_test(NAME scenario.hardware_against_emulator.check
  COMMAND ${WACO_CLI} check ${CMAKE_BINARY_DIR}/test_out/hardware_against_emulator/results.json
          -r ${WACO_SOURCE_DIR}/scenarios/reference/hardware_against_emulator.json)
set_tests_properties(scenario.hardware_against_emulator.run PROPERTIES FIXTURES_SETUP hardware_run TIMEOUT 120 LABELS hil
                     RUN_SERIAL TRUE)
set_tests_properties(scenario.hardware_against_emulator.check PROPERTIES FIXTURES_REQUIRED hardware_run LABELS hil)
add_test(NAME cli.hardware_without_truth_is_refused
  COMMAND ${EXPECT} 2 "without hardware.truth_tcp" ${WACO_CLI} run ${WACO_SOURCE_DIR}/scenarios/e2e_short.yaml
          --robot hardware --out ${CMAKE_BINARY_DIR}/test_out/hw_no_truth)
add_test(NAME cli.hil_refuses_a_driver_scenario
  COMMAND ${EXPECT} 2 "--robot hil runs missions.*scripted driver" ${WACO_CLI} run ${WACO_SOURCE_DIR}/scenarios/smoke.yaml
          --robot hil --out ${CMAKE_BINARY_DIR}/test_out/hil_driver)

# The README's headline figures: a reduced run of each paper scenario (two runs
# per location) in the default set, the full 30 runs under the label `long`
# (./scripts/test.sh -L long; about 10 minutes each, docs/testing.md).
foreach(paper paper_experiment paper_conditions paper_simplified_model)
  waco_scenario_test(${paper}_short SCENARIO ${paper} ARGS --no-render --set experiment.runs=6)
  waco_scenario_test(${paper} LABELS long TIMEOUT 3600)
endforeach()

# The libFuzzer targets (tests/fuzz): built in build/fuzz with clang, each run
# for a few seconds on its corpus as ctest test fuzz.<name> (label fuzz).
include(${WACO_SOURCE_DIR}/cmake/WacoFuzz.cmake)
waco_add_fuzz_build()
# The device targets' seeds come from the emulator answering the drivers' encoders
# (tests/fuzz/seeds/make_device_seeds.cpp; built on request only).
add_executable(fuzz_make_device_seeds EXCLUDE_FROM_ALL fuzz/seeds/make_device_seeds.cpp)
target_link_libraries(fuzz_make_device_seeds PRIVATE waco_emulator waco_drivers_roboteq waco_drivers_laser_head
                      waco_drivers_xsens)
