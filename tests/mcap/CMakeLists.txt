# The MCAP file format (logging/mcap): record layouts against the
# specification, round trips for each compression, CRC failures, truncated
# files, the Bus; and the MCAP TypeScript reader (@mcap/core, under Node) on
# files this writer made.
waco_test(test_mcap
  SOURCES mcap/bus_test.cpp mcap/layout_test.cpp mcap/roundtrip_test.cpp
  DEPS waco_mcap waco_test_support)

add_executable(mcap_sample_writer mcap/sample_writer.cpp)
target_link_libraries(mcap_sample_writer PRIVATE waco_mcap waco_test_support nlohmann_json::nlohmann_json)
target_compile_options(mcap_sample_writer PRIVATE -Wall -Wextra -Wno-unused-parameter)
# Needs node >= 18 and npm; installs tests/mcap/node/node_modules from the
# committed package-lock.json the first time (npm ci). Fails, not skips, without them.
add_test(NAME mcap.node_reader_validates
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mcap/run_node_validate.sh
          $<TARGET_FILE:mcap_sample_writer> ${CMAKE_CURRENT_SOURCE_DIR}/mcap/node ${CMAKE_BINARY_DIR}/test_out/mcap_node)
set_tests_properties(mcap.node_reader_validates PROPERTIES TIMEOUT 300 LABELS mcap RESOURCE_LOCK mcap_node_client)

# Write speed and compression ratio on LiDAR-like sweeps (not a test: prints JSON).
add_executable(mcap_write_bench mcap/write_bench.cpp)
target_link_libraries(mcap_write_bench PRIVATE waco_mcap)
target_compile_options(mcap_write_bench PRIVATE -Wall -Wextra -Wno-unused-parameter)
