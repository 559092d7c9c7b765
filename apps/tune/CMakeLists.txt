# `waco tune` (docs/tuning.md): the tuning file, NLopt's search in normalized
# coordinates, the SQLite evaluation store, the local and Slurm backends, the report.
find_package(SQLite3 REQUIRED)
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt)
waco_module(waco_tune
  SOURCES src/tuning.cpp src/space.cpp src/objective.cpp src/store.cpp src/local_backend.cpp src/override_file.cpp
          src/tune.cpp src/report.cpp src/bench_tune.cpp src/slurm_backend.cpp
  DEPS waco_runner waco_common nlohmann_json::nlohmann_json
  PRIVATE_DEPS SQLite::SQLite3 PkgConfig::NLOPT spdlog::spdlog)
# The run report's SVG plots and text helpers (apps/runner/src/report/).
target_include_directories(waco_tune PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../runner/src)
target_link_libraries(waco PRIVATE waco_tune)
