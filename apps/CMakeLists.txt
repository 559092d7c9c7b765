# Applications: the scenario runner library (where simulator and stack meet) and
# the `waco` command-line tool.
waco_module(waco_runner
  SOURCES runner/src/scenario.cpp runner/src/lockstep.cpp runner/src/recorder.cpp
          runner/src/scripted_driver.cpp runner/src/run.cpp runner/src/profile_results.cpp runner/src/build_info.cpp runner/src/bench.cpp runner/src/check.cpp runner/src/input_file.cpp runner/src/stack_components.cpp runner/src/stations.cpp runner/src/task_results.cpp runner/src/mission.cpp runner/src/motion_metrics.cpp runner/src/mission_tasks.cpp runner/src/mission_trace.cpp runner/src/mission_results.cpp runner/src/mission_faults.cpp runner/src/world.cpp runner/src/operator_link.cpp runner/src/report.cpp runner/src/report/results_reader.cpp runner/src/report/svg.cpp runner/src/report/sections.cpp runner/src/report/text.cpp runner/src/bench_mpc.cpp runner/src/site_info.cpp runner/src/renders.cpp runner/src/task_journal.cpp runner/src/replay.cpp runner/src/mission_stack.cpp
          runner/src/log_channels.cpp runner/src/stack_recorder.cpp runner/src/live_view.cpp
          runner/src/realtime.cpp runner/src/hil.cpp runner/src/hil_truth.cpp runner/src/child_process.cpp runner/src/bench_hil.cpp
  DEPS waco_sim waco_render waco_common waco_estimation waco_manager waco_planning waco_mpc waco_mpc_ipopt waco_control
       waco_rosbridge waco_sim_fixtures waco_emulator waco_hardware_robot waco_mcap waco_foxglove waco_replay waco_live
       nlohmann_json::nlohmann_json
  PRIVATE_DEPS spdlog::spdlog)
target_include_directories(waco_runner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/runner/include)

# The ICP peer comparison (waco bench localization) is built only when Open3D is
# installed, so the main build stays lean.
option(WACO_PEER_OPEN3D "Compare ICP with Open3D's in benchmarks" ${Open3D_FOUND})
if(WACO_PEER_OPEN3D AND Open3D_FOUND)
  target_sources(waco_runner PRIVATE runner/src/peer_open3d.cpp)
  target_link_libraries(waco_runner PRIVATE Open3D::Open3D)
  message(STATUS "waco: ICP peer comparison with Open3D ${Open3D_VERSION}")
else()
  target_sources(waco_runner PRIVATE runner/src/peer_none.cpp)
endif()
add_dependencies(waco_runner waco_git_rev)
target_include_directories(waco_runner PRIVATE ${CMAKE_BINARY_DIR}/generated)

add_executable(waco waco/main.cpp)
target_link_libraries(waco PRIVATE waco_runner CLI11::CLI11 spdlog::spdlog)
target_compile_options(waco PRIVATE -Wall -Wextra)

# `waco tune` (docs/tuning.md): parameter search over batches of runs.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tune/CMakeLists.txt)
  add_subdirectory(tune)
endif()
