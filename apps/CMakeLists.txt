# Applications: the scenario runner library (where simulator and stack meet) and
# the `waco` command-line tool.
waco_module(waco_runner
  SOURCES runner/src/scenario.cpp runner/src/lockstep.cpp runner/src/recorder.cpp
          runner/src/scripted_driver.cpp runner/src/run.cpp runner/src/bench.cpp runner/src/check.cpp
  DEPS waco_sim waco_render waco_common nlohmann_json::nlohmann_json
  PRIVATE_DEPS spdlog::spdlog)
target_include_directories(waco_runner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/runner/include)
target_compile_definitions(waco_runner PRIVATE WACO_GIT_REV="${WACO_GIT_REV}")

add_executable(waco waco/main.cpp)
target_link_libraries(waco PRIVATE waco_runner CLI11::CLI11 spdlog::spdlog)
target_compile_options(waco PRIVATE -Wall -Wextra)
