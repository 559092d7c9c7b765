#pragma once
// What a replay needs to know about the run it replays, recorded once at the
// start of every run's log (docs/logs.md): the run on /run/info (scenario file,
// overrides, seed, the physics step and the estimator's period, which the
// replay's clock reproduces) and the robot's HardwareInfo on /hal/info.
// JSON messages with their JSON Schemas (waco/foxglove/json_schema.hpp's
// conventions); decoders throw foxglove::DecodeError naming the field.
//
// Pure functions, any thread.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "waco/hal_iface/types.hpp"

namespace waco::replay {

inline constexpr const char* kRunInfoTopic = "/run/info";
inline constexpr const char* kRunInfoSchemaName = "waco.RunInfo";
inline constexpr const char* kHardwareInfoTopic = "/hal/info";
inline constexpr const char* kHardwareInfoSchemaName = "waco.HardwareInfo";

struct RunInfo {
  std::string scenario_file;            // as the run loaded it (absolute)
  std::vector<std::string> overrides;   // --set assignments, in order
  std::uint64_t seed = 0;
  std::string robot;                    // "sim", "hil", "hardware"
  double timestep_s = 0.0;              // the lockstep clock's step (0: real time)
  double estimator_period_s = 0.0;      // 0: the run had no estimator
  std::string build;                    // the build's git revision
};

std::string RunInfoSchema();
std::string EncodeRunInfo(const RunInfo& info);
RunInfo DecodeRunInfo(std::string_view json);

std::string HardwareInfoSchema();
std::string EncodeHardwareInfo(const hal::HardwareInfo& info);
hal::HardwareInfo DecodeHardwareInfo(std::string_view json);

}  // namespace waco::replay
