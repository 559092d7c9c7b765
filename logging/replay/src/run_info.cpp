#include "waco/replay/run_info.hpp"

#include "waco/foxglove/json_schema.hpp"

namespace waco::replay {

using foxglove::Json;

namespace {

Json ArmSchema(std::string_view what) {
  return foxglove::FixedArraySchema(foxglove::NumberSchema(what), hal::kNumArmJoints, what);
}
Json NamesSchema(std::size_t n, std::string_view what) {
  return foxglove::FixedArraySchema(foxglove::StringSchema(what), n, what);
}

template <std::size_t N>
Json Strings(const std::array<std::string, N>& v) {
  Json a = Json::array();
  for (const auto& s : v) a.push_back(s);
  return a;
}

template <std::size_t N>
std::array<std::string, N> StringsOf(const foxglove::Fields& f, std::string_view key) {
  const Json& a = f.Array(key, N);
  std::array<std::string, N> v;
  for (std::size_t i = 0; i < N; ++i) {
    if (!a[i].is_string()) f.Fail(f.Item(key, i), a[i], "a string");
    v[i] = a[i].get<std::string>();
  }
  return v;
}

}  // namespace

std::string RunInfoSchema() {
  using namespace foxglove;
  return SchemaText(ObjectSchema(
      kRunInfoSchemaName, "The run a log holds: what `waco replay` needs to rebuild its stack.",
      {{"scenario_file", StringSchema("scenario file the run loaded")},
       {"overrides", ArraySchema(StringSchema("dotted.key=value"), "--set assignments, in order")},
       {"seed", IntegerSchema("the run's seed", 0, UINT64_MAX)},
       {"robot", EnumSchema({"sim", "hil", "hardware"}, "the robot the run drove")},
       {"timestep_s", NumberSchema("lockstep physics step (s); 0 in real time")},
       {"estimator_period_s", NumberSchema("estimator tick period (s); 0: none")},
       {"build", StringSchema("git revision of the build")}}));
}

std::string EncodeRunInfo(const RunInfo& info) {
  Json j = {{"scenario_file", info.scenario_file}, {"overrides", info.overrides}, {"seed", info.seed},
            {"robot", info.robot}, {"timestep_s", foxglove::NumberJson(info.timestep_s)},
            {"estimator_period_s", foxglove::NumberJson(info.estimator_period_s)}, {"build", info.build}};
  return foxglove::MessageText(j);
}

RunInfo DecodeRunInfo(std::string_view json) {
  const Json j = foxglove::ParseMessage(json, kRunInfoSchemaName);
  const foxglove::Fields f(j, kRunInfoSchemaName);
  RunInfo info;
  info.scenario_file = f.String("scenario_file");
  const Json& o = f.Array("overrides");
  for (std::size_t i = 0; i < o.size(); ++i) {
    if (!o[i].is_string()) f.Fail(f.Item("overrides", i), o[i], "a string");
    info.overrides.push_back(o[i].get<std::string>());
  }
  info.seed = f.UInt("seed", UINT64_MAX);
  info.robot = f.String("robot");
  if (info.robot != "sim" && info.robot != "hil" && info.robot != "hardware")
    f.Fail(f.PathOf("robot"), f.Get("robot"), "sim, hil or hardware");
  info.timestep_s = f.Number("timestep_s");
  info.estimator_period_s = f.Number("estimator_period_s");
  if (!(info.timestep_s >= 0.0)) f.Fail(f.PathOf("timestep_s"), f.Get("timestep_s"), "a step >= 0 s");
  if (!(info.estimator_period_s >= 0.0))
    f.Fail(f.PathOf("estimator_period_s"), f.Get("estimator_period_s"), "a period >= 0 s");
  info.build = f.String("build");
  return info;
}

std::string HardwareInfoSchema() {
  using namespace foxglove;
  return SchemaText(ObjectSchema(
      kHardwareInfoSchemaName, "hal::HardwareInfo: static facts of the robot a run drove (SI units).",
      {{"implementation", StringSchema("sim, mock, hil, ...")},
       {"wheel_encoder_ticks_per_rev", NumberSchema("encoder ticks per wheel revolution")},
       {"imu_rate_hz", NumberSchema("Hz")},
       {"wheel_encoder_rate_hz", NumberSchema("Hz")},
       {"lidar_rate_hz", NumberSchema("Hz")},
       {"arm_state_rate_hz", NumberSchema("Hz")},
       {"wheel_joint_names", NamesSchema(hal::kNumWheels, "URDF joint names")},
       {"arm_joint_names", NamesSchema(hal::kNumArmJoints, "URDF joint names")},
       {"command_timeout_s", NumberSchema("command watchdog (s); 0: none")},
       {"command_latency_s", NumberSchema("longest Write()-to-applied time (s)")},
       {"wheel_velocity_limit_radps", NumberSchema("rad/s")},
       {"arm_position_lower_rad", ArmSchema("rad")},
       {"arm_position_upper_rad", ArmSchema("rad")},
       {"arm_velocity_limit_radps", ArmSchema("rad/s")},
       {"arm_torque_limit_Nm", ArmSchema("N m")}}));
}

std::string EncodeHardwareInfo(const hal::HardwareInfo& i) {
  using foxglove::NumberJson;
  using foxglove::NumbersJson;
  Json j = {{"implementation", i.implementation},
            {"wheel_encoder_ticks_per_rev", NumberJson(i.wheel_encoder_ticks_per_rev)},
            {"imu_rate_hz", NumberJson(i.imu_rate_hz)},
            {"wheel_encoder_rate_hz", NumberJson(i.wheel_encoder_rate_hz)},
            {"lidar_rate_hz", NumberJson(i.lidar_rate_hz)},
            {"arm_state_rate_hz", NumberJson(i.arm_state_rate_hz)},
            {"wheel_joint_names", Strings(i.wheel_joint_names)},
            {"arm_joint_names", Strings(i.arm_joint_names)},
            {"command_timeout_s", NumberJson(i.command_timeout_s)},
            {"command_latency_s", NumberJson(i.command_latency_s)},
            {"wheel_velocity_limit_radps", NumberJson(i.wheel_velocity_limit_radps)},
            {"arm_position_lower_rad", NumbersJson(i.arm_position_lower_rad)},
            {"arm_position_upper_rad", NumbersJson(i.arm_position_upper_rad)},
            {"arm_velocity_limit_radps", NumbersJson(i.arm_velocity_limit_radps)},
            {"arm_torque_limit_Nm", NumbersJson(i.arm_torque_limit_Nm)}};
  return foxglove::MessageText(j);
}

hal::HardwareInfo DecodeHardwareInfo(std::string_view json) {
  const Json j = foxglove::ParseMessage(json, kHardwareInfoSchemaName);
  const foxglove::Fields f(j, kHardwareInfoSchemaName);
  hal::HardwareInfo i;
  i.implementation = f.String("implementation");
  i.wheel_encoder_ticks_per_rev = f.Number("wheel_encoder_ticks_per_rev");
  i.imu_rate_hz = f.Number("imu_rate_hz");
  i.wheel_encoder_rate_hz = f.Number("wheel_encoder_rate_hz");
  i.lidar_rate_hz = f.Number("lidar_rate_hz");
  i.arm_state_rate_hz = f.Number("arm_state_rate_hz");
  i.wheel_joint_names = StringsOf<hal::kNumWheels>(f, "wheel_joint_names");
  i.arm_joint_names = StringsOf<hal::kNumArmJoints>(f, "arm_joint_names");
  i.command_timeout_s = f.Number("command_timeout_s");
  i.command_latency_s = f.Number("command_latency_s");
  i.wheel_velocity_limit_radps = f.Number("wheel_velocity_limit_radps");
  i.arm_position_lower_rad = f.Numbers<hal::kNumArmJoints>("arm_position_lower_rad");
  i.arm_position_upper_rad = f.Numbers<hal::kNumArmJoints>("arm_position_upper_rad");
  i.arm_velocity_limit_radps = f.Numbers<hal::kNumArmJoints>("arm_velocity_limit_radps");
  i.arm_torque_limit_Nm = f.Numbers<hal::kNumArmJoints>("arm_torque_limit_Nm");
  if (!(i.wheel_encoder_ticks_per_rev > 0.0))
    f.Fail(f.PathOf("wheel_encoder_ticks_per_rev"), f.Get("wheel_encoder_ticks_per_rev"), "ticks > 0");
  return i;
}

}  // namespace waco::replay
