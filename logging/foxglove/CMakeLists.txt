# Foxglove's published message schemas and the project's own (waco.*), with
# their JSON codecs: what a run's MCAP file and the live view carry
# (docs/logs.md). Pure functions; may use common, hal_iface and stack headers.
waco_module(waco_foxglove
  SOURCES src/json_schema.cpp src/hal_messages.cpp
          src/frames.cpp src/scene.cpp src/stack_messages.cpp src/truth_messages.cpp
  DEPS waco_hal_iface waco_mcap nlohmann_json::nlohmann_json
       waco_common waco_estimation waco_planning waco_fine_localization
  PRIVATE_DEPS waco_common)
