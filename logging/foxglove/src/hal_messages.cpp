#include "waco/foxglove/hal_messages.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <limits>
#include <vector>

#include "waco/common/base64.hpp"

namespace waco::foxglove {

namespace {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "the point layout is little-endian; a big-endian host must swap the bytes");

constexpr std::uint64_t kUInt32Max = std::numeric_limits<std::uint32_t>::max();
constexpr std::size_t kJsonOverheadBytes = 512;   // a message's text beside its numbers or its points

const char* const kImuName = "waco.ImuSample";
const char* const kEncoderName = "waco.WheelEncoderSample";
const char* const kPointCloudName = "foxglove.PointCloud";
const char* const kArmName = "waco.ArmJointState";
const char* const kLaserName = "waco.LaserDistanceReading";
const char* const kCommandName = "waco.Commands";
const char* const kTriggerName = "waco.LaserTrigger";
const char* const kHealthName = "waco.DeviceHealth";
const char* const kReadName = "waco.HalRead";

// foxglove.PackedElementField's NumericType values.
constexpr int kUInt8Type = 1;
constexpr int kFloat32Type = 7;
struct PointField {
  const char* name;
  std::uint32_t offset;
  int type;
};
constexpr PointField kPointFields[] = {{"x", 0, kFloat32Type},         {"y", 4, kFloat32Type},
                                       {"z", 8, kFloat32Type},         {"intensity", 12, kFloat32Type},
                                       {"t_offset_s", 16, kFloat32Type}, {"ring", 20, kUInt8Type}};
constexpr std::size_t kPointFloats = 5;
static_assert(kPointFloats * sizeof(float) + 1 == kLidarPointStrideBytes);

constexpr hal::Status kStatuses[] = {hal::Status::kOk, hal::Status::kNotConfigured, hal::Status::kNotActive,
                                     hal::Status::kInvalidCommand, hal::Status::kDeviceError};
constexpr hal::DeviceHealth kHealths[] = {hal::DeviceHealth::kOk, hal::DeviceHealth::kStale,
                                          hal::DeviceHealth::kFault, hal::DeviceHealth::kEmergencyStop,
                                          hal::DeviceHealth::kHolding};
const char* const kJointPositionMode = "joint_position";
const char* const kTorqueMode = "torque";

// --- schema pieces ---

Json TimeS(const char* what) { return NumberSchema(std::string(what) + " (s, robot clock)"); }
Json Numbers(std::size_t n, const char* description) {
  return FixedArraySchema(NumberSchema(""), n, description);
}
Json StatusSchema() {
  return EnumSchema({hal::ToString(kStatuses[0]), hal::ToString(kStatuses[1]), hal::ToString(kStatuses[2]),
                     hal::ToString(kStatuses[3]), hal::ToString(kStatuses[4])},
                    "the hal::Status the robot answered");
}
SchemaDoc Doc(const char* name, Json schema) { return {name, SchemaText(std::move(schema))}; }

// --- reading pieces ---

hal::Status StatusFrom(const Fields& f, std::string_view key) {
  const std::string s = f.String(key);
  for (hal::Status st : kStatuses)
    if (s == hal::ToString(st)) return st;
  f.Fail(f.PathOf(key), s, "a hal status (\"ok\", \"not configured\", \"not active\", \"invalid command\", "
                           "\"device error\")");
}

template <std::size_t N>
std::array<std::int64_t, N> Int64s(const Fields& f, std::string_view key) {
  const Json& a = f.Array(key, N);
  std::array<std::int64_t, N> v{};
  for (std::size_t i = 0; i < N; ++i) v[i] = f.Int64At(a[i], f.Item(key, i));
  return v;
}

// Parses `json` as a message `name` and reads it with `read(const Fields&)`.
template <class Read>
auto DecodeWith(std::string_view json, const char* name, Read&& read) {
  const Json j = ParseMessage(json, name);
  return read(Fields(j, name));
}

std::uint32_t UInt32(const Fields& f, std::string_view key) { return static_cast<std::uint32_t>(f.UInt(key, kUInt32Max)); }

}  // namespace

// --- ImuSample ---------------------------------------------------------------

SchemaDoc ImuSampleSchema() {
  return Doc(kImuName, ObjectSchema(kImuName, "One IMU sample in the imu frame (hal::ImuSample)",
                                    {{"t_s", TimeS("measurement time")},
                                     {"t_arrival_s", TimeS("arrival time")},
                                     {"angular_velocity_radps", Numbers(3, "rad/s, imu frame")},
                                     {"specific_force_mps2", Numbers(3, "m/s^2, imu frame; +9.81 z at rest")}}));
}

std::string EncodeImuSample(const hal::ImuSample& s) {
  JsonWriter w(kJsonOverheadBytes);
  w.BeginObject().Key("t_s").Number(s.t_s).Key("t_arrival_s").Number(s.t_arrival_s);
  w.Key("angular_velocity_radps").Numbers(s.angular_velocity_radps);
  w.Key("specific_force_mps2").Numbers(s.specific_force_mps2).EndObject();
  return std::move(w.text());
}

hal::ImuSample DecodeImuSample(std::string_view json) {
  return DecodeWith(json, kImuName, [](const Fields& f) {
    hal::ImuSample s;
    s.t_s = f.Number("t_s");
    s.t_arrival_s = f.Number("t_arrival_s");
    s.angular_velocity_radps = f.Numbers<3>("angular_velocity_radps");
    s.specific_force_mps2 = f.Numbers<3>("specific_force_mps2");
    return s;
  });
}

// --- WheelEncoderSample --------------------------------------------------------

SchemaDoc WheelEncoderSampleSchema() {
  const Json tick = IntegerSchema("", std::numeric_limits<std::int64_t>::min(),
                                  std::uint64_t(std::numeric_limits<std::int64_t>::max()));
  return Doc(kEncoderName,
             ObjectSchema(kEncoderName, "Cumulative wheel encoder counts (hal::WheelEncoderSample)",
                          {{"t_s", TimeS("measurement time")},
                           {"t_arrival_s", TimeS("arrival time")},
                           {"ticks", FixedArraySchema(tick, hal::kNumWheels,
                                                      "counts: front_left, front_right, rear_left, rear_right")}}));
}

std::string EncodeWheelEncoderSample(const hal::WheelEncoderSample& s) {
  JsonWriter w(kJsonOverheadBytes);
  w.BeginObject().Key("t_s").Number(s.t_s).Key("t_arrival_s").Number(s.t_arrival_s).Key("ticks").BeginArray();
  for (std::int64_t t : s.ticks) w.Int(t);
  w.EndArray().EndObject();
  return std::move(w.text());
}

hal::WheelEncoderSample DecodeWheelEncoderSample(std::string_view json) {
  return DecodeWith(json, kEncoderName, [](const Fields& f) {
    hal::WheelEncoderSample s;
    s.t_s = f.Number("t_s");
    s.t_arrival_s = f.Number("t_arrival_s");
    s.ticks = Int64s<hal::kNumWheels>(f, "ticks");
    return s;
  });
}

// --- LidarScan as foxglove.PointCloud --------------------------------------------

SchemaDoc LidarScanSchema() {
  const Json vec3 = ObjectSchema("foxglove.Vector3", "", {{"x", NumberSchema("")}, {"y", NumberSchema("")},
                                                          {"z", NumberSchema("")}});
  const Json quat = ObjectSchema("foxglove.Quaternion", "", {{"x", NumberSchema("")}, {"y", NumberSchema("")},
                                                             {"z", NumberSchema("")}, {"w", NumberSchema("")}});
  const Json field = ObjectSchema("foxglove.PackedElementField", "",
                                  {{"name", StringSchema("")},
                                   {"offset", IntegerSchema("bytes from the point's start", 0, kUInt32Max)},
                                   {"type", IntegerSchema("NumericType: 1 UINT8, 7 FLOAT32", 0, 8)}});
  Json data = StringSchema("points, Base64: 21 bytes each, little-endian");
  data["contentEncoding"] = "base64";
  return Doc(kPointCloudName,
             ObjectSchema(kPointCloudName, "One VLP-16 revolution in the lidar frame (hal::LidarScan)",
                          {{"timestamp", TimeSchema("the sweep's first firing (t_start_s)")},
                           {"frame_id", StringSchema("\"lidar\"")},
                           {"pose", ObjectSchema("foxglove.Pose", "identity", {{"position", vec3},
                                                                               {"orientation", quat}})},
                           {"point_stride", IntegerSchema("bytes per point (21)", 0, kUInt32Max)},
                           {"fields", ArraySchema(field, "x y z intensity t_offset_s (FLOAT32), ring (UINT8)")},
                           {"data", data},
                           {"t_start_s", TimeS("first firing")},
                           {"t_end_s", TimeS("last firing")},
                           {"t_arrival_s", TimeS("when the whole sweep had arrived")},
                           {"sequence", IntegerSchema("revolution counter", 0, kUInt32Max)}}));
}

namespace {
// Packs the points into the 21-byte layout and appends their Base64 to `out`,
// a block at a time (21 bytes are 28 characters: blocks join without padding),
// so that the packed bytes stay in the cache.
void AppendPointsBase64(const std::vector<hal::LidarPoint>& points, std::string& out) {
  constexpr std::size_t kBlockPoints = 1024;
  std::array<char, kBlockPoints * kLidarPointStrideBytes> block;
  for (std::size_t first = 0; first < points.size(); first += kBlockPoints) {
    const std::size_t n = std::min(kBlockPoints, points.size() - first);
    char* o = block.data();
    for (std::size_t i = first; i < first + n; ++i, o += kLidarPointStrideBytes) {
      const hal::LidarPoint& p = points[i];
      const float f[kPointFloats] = {p.x_m, p.y_m, p.z_m, p.intensity, p.t_offset_s};
      std::memcpy(o, f, sizeof(f));
      o[sizeof(f)] = static_cast<char>(p.ring);
    }
    common::AppendBase64(std::string_view(block.data(), n * kLidarPointStrideBytes), out);
  }
}
}  // namespace

std::string EncodeLidarScan(const hal::LidarScan& scan) {
  JsonWriter w(scan.points.size() * kLidarPointStrideBytes / 3 * 4 + kJsonOverheadBytes);
  w.BeginObject().Key("timestamp").BeginObject();
  const Json t = TimeJson(scan.t_start_s);
  w.Key("sec").UInt(t["sec"].get<std::uint64_t>()).Key("nsec").UInt(t["nsec"].get<std::uint64_t>()).EndObject();
  w.Key("frame_id").String(kLidarFrame).Key("pose").BeginObject();
  w.Key("position").BeginObject().Key("x").Number(0.0).Key("y").Number(0.0).Key("z").Number(0.0).EndObject();
  w.Key("orientation").BeginObject().Key("x").Number(0.0).Key("y").Number(0.0).Key("z").Number(0.0);
  w.Key("w").Number(1.0).EndObject().EndObject();
  w.Key("point_stride").UInt(kLidarPointStrideBytes).Key("fields").BeginArray();
  for (const PointField& pf : kPointFields)
    w.BeginObject().Key("name").String(pf.name).Key("offset").UInt(pf.offset).Key("type").Int(pf.type).EndObject();
  w.EndArray().Key("t_start_s").Number(scan.t_start_s).Key("t_end_s").Number(scan.t_end_s);
  w.Key("t_arrival_s").Number(scan.t_arrival_s).Key("sequence").UInt(scan.sequence);
  w.Key("data").StringAppendedBy([&](std::string& out) { AppendPointsBase64(scan.points, out); }).EndObject();
  return std::move(w.text());
}

namespace {
// The cloud's layout must be ours exactly (stride, fields, frame).
void CheckPointLayout(const Fields& f) {
  if (f.String("frame_id") != kLidarFrame) f.Fail(f.PathOf("frame_id"), f.Get("frame_id"), "\"lidar\"");
  if (f.UInt("point_stride", kUInt32Max) != kLidarPointStrideBytes)
    f.Fail(f.PathOf("point_stride"), f.Get("point_stride"), "21 (the hal point layout)");
  const Json& fields = f.Array("fields", std::size(kPointFields));
  for (std::size_t i = 0; i < std::size(kPointFields); ++i) {
    const Fields pf(fields[i], f.message(), f.Item("fields", i));
    const PointField& want = kPointFields[i];
    if (pf.String("name") != want.name || pf.UInt("offset", kUInt32Max) != want.offset ||
        pf.UInt("type", kUInt32Max) != std::uint64_t(want.type))
      f.Fail(f.Item("fields", i), fields[i],
             std::string("{\"name\": \"") + want.name + "\", \"offset\": " + std::to_string(want.offset) +
                 ", \"type\": " + std::to_string(want.type) + "} (the hal point layout)");
  }
}
}  // namespace

hal::LidarScan DecodeLidarScan(std::string_view json) {
  return DecodeWith(json, kPointCloudName, [](const Fields& f) {
    CheckPointLayout(f);
    hal::LidarScan scan;
    scan.t_start_s = f.Number("t_start_s");
    scan.t_end_s = f.Number("t_end_s");
    scan.t_arrival_s = f.Number("t_arrival_s");
    scan.sequence = UInt32(f, "sequence");
    const Json& data = f.Get("data");
    if (!data.is_string()) f.Fail(f.PathOf("data"), data, "a Base64 string");
    std::size_t bad_at = 0;
    const auto bytes = common::DecodeBase64(data.get_ref<const std::string&>(), &bad_at);
    if (!bytes)
      throw DecodeError(std::string(kPointCloudName) + ": field 'data' is not Base64 (at character " +
                        std::to_string(bad_at) + ")");
    if (bytes->size() % kLidarPointStrideBytes != 0)
      throw DecodeError(std::string(kPointCloudName) + ": field 'data' holds " + std::to_string(bytes->size()) +
                        " bytes, not a whole number of 21-byte points");
    scan.points.resize(bytes->size() / kLidarPointStrideBytes);
    const char* in = bytes->data();
    for (hal::LidarPoint& p : scan.points) {
      float v[kPointFloats];
      std::memcpy(v, in, sizeof(v));
      p = {v[0], v[1], v[2], v[3], v[4], static_cast<std::uint8_t>(in[sizeof(v)])};
      in += kLidarPointStrideBytes;
    }
    return scan;
  });
}

// --- ArmJointState -------------------------------------------------------------

SchemaDoc ArmJointStateSchema() {
  return Doc(kArmName, ObjectSchema(kArmName, "The arm's joints as its encoders report them (hal::ArmJointState)",
                                    {{"t_s", TimeS("measurement time")},
                                     {"t_arrival_s", TimeS("arrival time")},
                                     {"position_rad", Numbers(hal::kNumArmJoints, "rad, joints 1..6")},
                                     {"velocity_radps", Numbers(hal::kNumArmJoints, "rad/s")},
                                     {"torque_Nm", Numbers(hal::kNumArmJoints, "N m")},
                                     {"position_mode", BooleanSchema("true in joint-position mode")}}));
}

std::string EncodeArmJointState(const hal::ArmJointState& s) {
  JsonWriter w(kJsonOverheadBytes);
  w.BeginObject().Key("t_s").Number(s.t_s).Key("t_arrival_s").Number(s.t_arrival_s);
  w.Key("position_rad").Numbers(s.position_rad).Key("velocity_radps").Numbers(s.velocity_radps);
  w.Key("torque_Nm").Numbers(s.torque_Nm).Key("position_mode").Bool(s.position_mode).EndObject();
  return std::move(w.text());
}

hal::ArmJointState DecodeArmJointState(std::string_view json) {
  return DecodeWith(json, kArmName, [](const Fields& f) {
    hal::ArmJointState s;
    s.t_s = f.Number("t_s");
    s.t_arrival_s = f.Number("t_arrival_s");
    s.position_rad = f.Numbers<hal::kNumArmJoints>("position_rad");
    s.velocity_radps = f.Numbers<hal::kNumArmJoints>("velocity_radps");
    s.torque_Nm = f.Numbers<hal::kNumArmJoints>("torque_Nm");
    s.position_mode = f.Bool("position_mode");
    return s;
  });
}

// --- LaserDistanceReading --------------------------------------------------------

SchemaDoc LaserDistanceReadingSchema() {
  return Doc(kLaserName,
             ObjectSchema(kLaserName, "One triggered measurement of lds_0..2 (hal::LaserDistanceReading)",
                          {{"t_s", TimeS("measurement time")},
                           {"t_arrival_s", TimeS("arrival time")},
                           {"trigger_id", IntegerSchema("the trigger's id", 0, kUInt32Max)},
                           {"range_m", FixedArraySchema(NullableSchema(NumberSchema("m along +z of lds_i")),
                                                        hal::kNumLaserSensors, "null: no return")}}));
}

std::string EncodeLaserDistanceReading(const hal::LaserDistanceReading& r) {
  JsonWriter w(kJsonOverheadBytes);
  w.BeginObject().Key("t_s").Number(r.t_s).Key("t_arrival_s").Number(r.t_arrival_s);
  w.Key("trigger_id").UInt(r.trigger_id).Key("range_m").BeginArray();
  for (const auto& v : r.range_m) v ? w.Number(*v) : w.Null();
  w.EndArray().EndObject();
  return std::move(w.text());
}

hal::LaserDistanceReading DecodeLaserDistanceReading(std::string_view json) {
  return DecodeWith(json, kLaserName, [](const Fields& f) {
    hal::LaserDistanceReading r;
    r.t_s = f.Number("t_s");
    r.t_arrival_s = f.Number("t_arrival_s");
    r.trigger_id = UInt32(f, "trigger_id");
    const Json& a = f.Array("range_m", hal::kNumLaserSensors);
    for (int i = 0; i < hal::kNumLaserSensors; ++i)
      if (!a[i].is_null()) r.range_m[i] = f.NumberAt(a[i], f.Item("range_m", i));
    return r;
  });
}

// --- Commands (one Write) ----------------------------------------------------------

SchemaDoc CommandRecordSchema() {
  const Json wheels = ObjectSchema("", "wheel velocity set-points",
                                   {{"velocity_radps", Numbers(hal::kNumWheels, "rad/s, positive forward")}});
  const Json arm = ObjectSchema("", "arm command",
                                {{"mode", EnumSchema({kJointPositionMode, kTorqueMode}, "")},
                                 {"position_rad", Numbers(hal::kNumArmJoints, "rad (joint_position)")},
                                 {"velocity_radps", Numbers(hal::kNumArmJoints, "rad/s feed-forward")},
                                 {"torque_Nm", Numbers(hal::kNumArmJoints, "N m (torque)")}});
  return Doc(kCommandName, ObjectSchema(kCommandName, "One RobotInterface::Write and its status",
                                        {{"t_s", TimeS("write time")},
                                         {"wheels", NullableSchema(wheels)},
                                         {"arm", NullableSchema(arm)},
                                         {"status", StatusSchema()}}));
}

std::string EncodeCommandRecord(const CommandRecord& c) {
  JsonWriter w(kJsonOverheadBytes);
  w.BeginObject().Key("t_s").Number(c.t_s).Key("wheels");
  if (c.commands.wheels) w.BeginObject().Key("velocity_radps").Numbers(c.commands.wheels->velocity_radps).EndObject();
  else w.Null();
  w.Key("arm");
  if (const auto& a = c.commands.arm) {
    w.BeginObject().Key("mode").String(a->mode == hal::ArmMode::kJointPosition ? kJointPositionMode : kTorqueMode);
    w.Key("position_rad").Numbers(a->position_rad).Key("velocity_radps").Numbers(a->velocity_radps);
    w.Key("torque_Nm").Numbers(a->torque_Nm).EndObject();
  } else {
    w.Null();
  }
  w.Key("status").String(hal::ToString(c.status)).EndObject();
  return std::move(w.text());
}

CommandRecord DecodeCommandRecord(std::string_view json) {
  return DecodeWith(json, kCommandName, [](const Fields& f) {
    CommandRecord c;
    c.t_s = f.Number("t_s");
    f.Get("wheels");
    if (!f.IsNull("wheels")) c.commands.wheels = hal::WheelVelocityCommand{f.Object("wheels").Numbers<hal::kNumWheels>("velocity_radps")};
    f.Get("arm");
    if (!f.IsNull("arm")) {
      const Fields a = f.Object("arm");
      hal::ArmCommand arm;
      const std::string mode = a.String("mode");
      if (mode != kJointPositionMode && mode != kTorqueMode)
        a.Fail(a.PathOf("mode"), mode, "\"joint_position\" or \"torque\"");
      arm.mode = mode == kJointPositionMode ? hal::ArmMode::kJointPosition : hal::ArmMode::kTorque;
      arm.position_rad = a.Numbers<hal::kNumArmJoints>("position_rad");
      arm.velocity_radps = a.Numbers<hal::kNumArmJoints>("velocity_radps");
      arm.torque_Nm = a.Numbers<hal::kNumArmJoints>("torque_Nm");
      c.commands.arm = arm;
    }
    c.status = StatusFrom(f, "status");
    return c;
  });
}

// --- LaserTrigger ------------------------------------------------------------------

SchemaDoc LaserTriggerRecordSchema() {
  return Doc(kTriggerName, ObjectSchema(kTriggerName, "One RobotInterface::TriggerLaserDistance and its status",
                                        {{"t_s", TimeS("trigger time")},
                                         {"trigger_id", IntegerSchema("the id returned (0: failed)", 0, kUInt32Max)},
                                         {"status", StatusSchema()}}));
}

std::string EncodeLaserTriggerRecord(const LaserTriggerRecord& t) {
  JsonWriter w(kJsonOverheadBytes);
  w.BeginObject().Key("t_s").Number(t.t_s).Key("trigger_id").UInt(t.trigger_id);
  w.Key("status").String(hal::ToString(t.status)).EndObject();
  return std::move(w.text());
}

LaserTriggerRecord DecodeLaserTriggerRecord(std::string_view json) {
  return DecodeWith(json, kTriggerName, [](const Fields& f) {
    return LaserTriggerRecord{f.Number("t_s"), UInt32(f, "trigger_id"), StatusFrom(f, "status")};
  });
}

// --- DeviceHealth ------------------------------------------------------------------

SchemaDoc DeviceHealthRecordSchema() {
  const Json device = ObjectSchema(
      "", "",
      {{"device", EnumSchema({"imu", "base", "lidar", "arm", "laser_head"}, "")},
       {"health", EnumSchema({hal::ToString(kHealths[0]), hal::ToString(kHealths[1]), hal::ToString(kHealths[2]),
                              hal::ToString(kHealths[3]), hal::ToString(kHealths[4])},
                             "hal::DeviceHealth")},
       {"detail", StringSchema("empty when ok; what the implementation saw")}});
  return Doc(kHealthName, ObjectSchema(kHealthName, "The devices' health as a Read reported it (written on change)",
                                       {{"t_s", TimeS("the Read's time")},
                                        {"devices", FixedArraySchema(device, hal::kNumDevices,
                                                                     "imu, base, lidar, arm, laser_head")}}));
}

std::string EncodeDeviceHealthRecord(const DeviceHealthRecord& d) {
  JsonWriter w(kJsonOverheadBytes);
  w.BeginObject().Key("t_s").Number(d.t_s).Key("devices").BeginArray();
  for (int i = 0; i < hal::kNumDevices; ++i) {
    w.BeginObject().Key("device").String(hal::ToString(static_cast<hal::Device>(i)));
    w.Key("health").String(hal::ToString(d.devices[i].health)).Key("detail").String(d.devices[i].detail).EndObject();
  }
  w.EndArray().EndObject();
  return std::move(w.text());
}

DeviceHealthRecord DecodeDeviceHealthRecord(std::string_view json) {
  return DecodeWith(json, kHealthName, [](const Fields& f) {
    DeviceHealthRecord d;
    d.t_s = f.Number("t_s");
    const Json& a = f.Array("devices", hal::kNumDevices);
    for (int i = 0; i < hal::kNumDevices; ++i) {
      const Fields e(a[i], kHealthName, f.Item("devices", i));
      const char* want = hal::ToString(static_cast<hal::Device>(i));
      if (e.String("device") != want) e.Fail(e.PathOf("device"), e.Get("device"), std::string("\"") + want + "\"");
      const std::string health = e.String("health");
      bool known = false;
      for (hal::DeviceHealth h : kHealths)
        if (health == hal::ToString(h)) d.devices[i].health = h, known = true;
      if (!known) e.Fail(e.PathOf("health"), health, "ok, stale, fault, emergency_stop or holding");
      d.devices[i].detail = e.String("detail");
    }
    return d;
  });
}

// --- HalRead -----------------------------------------------------------------------

SchemaDoc ReadRecordSchema() {
  const auto count = [](const char* what) { return IntegerSchema(what, 0, kUInt32Max); };
  return Doc(kReadName, ObjectSchema(kReadName, "One RobotInterface::Read: written after the readings it delivered",
                                     {{"t_s", TimeS("the Read's time (Readings::t_s)")},
                                      {"status", StatusSchema()},
                                      {"imu", count("IMU samples delivered")},
                                      {"wheel_encoders", count("encoder samples delivered")},
                                      {"lidar_scans", count("sweeps delivered")},
                                      {"laser_distances", count("laser readings delivered")},
                                      {"arm", BooleanSchema("an arm state was delivered")}}));
}

std::string EncodeReadRecord(const ReadRecord& r) {
  JsonWriter w(kJsonOverheadBytes);
  w.BeginObject().Key("t_s").Number(r.t_s).Key("status").String(hal::ToString(r.status));
  w.Key("imu").UInt(r.imu).Key("wheel_encoders").UInt(r.wheel_encoders).Key("lidar_scans").UInt(r.lidar_scans);
  w.Key("laser_distances").UInt(r.laser_distances).Key("arm").Bool(r.arm).EndObject();
  return std::move(w.text());
}

ReadRecord DecodeReadRecord(std::string_view json) {
  return DecodeWith(json, kReadName, [](const Fields& f) {
    ReadRecord r;
    r.t_s = f.Number("t_s");
    r.status = StatusFrom(f, "status");
    r.imu = UInt32(f, "imu");
    r.wheel_encoders = UInt32(f, "wheel_encoders");
    r.lidar_scans = UInt32(f, "lidar_scans");
    r.laser_distances = UInt32(f, "laser_distances");
    r.arm = f.Bool("arm");
    return r;
  });
}

}  // namespace waco::foxglove
