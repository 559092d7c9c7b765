#pragma once
// The hal streams as messages of a run's log (docs/logs.md, "The hal topics"):
// for every hal_iface type a JSON Schema, a pure Encode (JSON text, message
// encoding "json") and a pure Decode that throws DecodeError naming the
// message, the field and the value. Encode then Decode gives back the value
// bit for bit (doubles, int64 ticks, float32 points; NaN as a quiet NaN), by
// the number convention of json_schema.hpp.
//
// Units and frames are hal_iface's (types.hpp): SI, robot-clock seconds, each
// reading in its sensor's frame. LiDAR sweeps are Foxglove's published
// foxglove.PointCloud (frame_id "lidar", identity pose, timestamp = t_start_s)
// so that Foxglove's 3D panel draws them: per point 21 bytes, little-endian,
// x y z intensity t_offset_s (float32 at 0, 4, 8, 12, 16) and ring (uint8 at
// 20), Base64 in `data`; the waco-only metadata rides along as extra
// properties of the same message (t_start_s, t_end_s, t_arrival_s, sequence:
// exact, unlike the {sec, nsec} timestamp), which Foxglove ignores.
//
// Pure functions, any thread.
#include <cstdint>
#include <string>
#include <string_view>

#include "waco/foxglove/json_schema.hpp"
#include "waco/hal_iface/robot_interface.hpp"
#include "waco/hal_iface/types.hpp"

namespace waco::foxglove {

// What an MCAP schema record holds: the schema's name and its document.
struct SchemaDoc {
  std::string name;   // e.g. "waco.ImuSample", "foxglove.PointCloud"
  std::string text;   // a JSON Schema document (schema encoding "jsonschema")
};

// The hal topics of a run's log.
inline constexpr const char* kHalImuTopic = "/hal/imu";
inline constexpr const char* kHalWheelEncodersTopic = "/hal/wheel_encoders";
inline constexpr const char* kHalLidarTopic = "/hal/lidar";
inline constexpr const char* kHalArmStateTopic = "/hal/arm_state";
inline constexpr const char* kHalLaserDistanceTopic = "/hal/laser_distance";
inline constexpr const char* kHalCommandsTopic = "/hal/commands";
inline constexpr const char* kHalLaserTriggerTopic = "/hal/laser_trigger";
inline constexpr const char* kHalDeviceHealthTopic = "/hal/device_health";
inline constexpr const char* kHalReadTopic = "/hal/read";

// The frame of the LiDAR sweeps (waco.urdf) and their point layout.
inline constexpr const char* kLidarFrame = "lidar";
inline constexpr std::uint32_t kLidarPointStrideBytes = 21;

// One Write() and the status the robot answered; t_s: the robot clock then.
struct CommandRecord {
  double t_s = 0.0;
  hal::Commands commands;
  hal::Status status = hal::Status::kOk;
};

// One TriggerLaserDistance(): the id it returned (0 when it failed).
struct LaserTriggerRecord {
  double t_s = 0.0;
  std::uint32_t trigger_id = 0;
  hal::Status status = hal::Status::kOk;
};

// The devices' health as a Read() at t_s reported it.
struct DeviceHealthRecord {
  double t_s = 0.0;
  hal::DeviceStatuses devices{};
};

// One Read(): its robot time, its status and how many readings of each kind
// it delivered (the readings themselves are on their topics).
struct ReadRecord {
  double t_s = 0.0;
  hal::Status status = hal::Status::kOk;
  std::uint32_t imu = 0, wheel_encoders = 0, lidar_scans = 0, laser_distances = 0;
  bool arm = false;
};

SchemaDoc ImuSampleSchema();
std::string EncodeImuSample(const hal::ImuSample& s);
hal::ImuSample DecodeImuSample(std::string_view json);

SchemaDoc WheelEncoderSampleSchema();
std::string EncodeWheelEncoderSample(const hal::WheelEncoderSample& s);
hal::WheelEncoderSample DecodeWheelEncoderSample(std::string_view json);

SchemaDoc LidarScanSchema();   // foxglove.PointCloud with the waco extras
std::string EncodeLidarScan(const hal::LidarScan& scan);
hal::LidarScan DecodeLidarScan(std::string_view json);

SchemaDoc ArmJointStateSchema();
std::string EncodeArmJointState(const hal::ArmJointState& s);
hal::ArmJointState DecodeArmJointState(std::string_view json);

SchemaDoc LaserDistanceReadingSchema();   // range_m: null = no return
std::string EncodeLaserDistanceReading(const hal::LaserDistanceReading& r);
hal::LaserDistanceReading DecodeLaserDistanceReading(std::string_view json);

SchemaDoc CommandRecordSchema();   // wheels, arm: null when the write left them unset
std::string EncodeCommandRecord(const CommandRecord& c);
CommandRecord DecodeCommandRecord(std::string_view json);

SchemaDoc LaserTriggerRecordSchema();
std::string EncodeLaserTriggerRecord(const LaserTriggerRecord& t);
LaserTriggerRecord DecodeLaserTriggerRecord(std::string_view json);

SchemaDoc DeviceHealthRecordSchema();   // the five devices in hal::Device order, by name
std::string EncodeDeviceHealthRecord(const DeviceHealthRecord& d);
DeviceHealthRecord DecodeDeviceHealthRecord(std::string_view json);

SchemaDoc ReadRecordSchema();
std::string EncodeReadRecord(const ReadRecord& r);
ReadRecord DecodeReadRecord(std::string_view json);

}  // namespace waco::foxglove
