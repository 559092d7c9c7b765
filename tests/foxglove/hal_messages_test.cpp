// The hal codecs (waco/foxglove/hal_messages.hpp): Encode then Decode gives
// back every field bit for bit, the PointCloud is Foxglove's layout, bad input
// is refused naming the field.
#include "waco/foxglove/hal_messages.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "waco/common/base64.hpp"

namespace waco::foxglove {
namespace {

constexpr double kSub = std::numeric_limits<double>::denorm_min();
constexpr double kMax = std::numeric_limits<double>::max();

template <class T>
bool SameBits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

template <std::size_t N>
void ExpectSameBits(const std::array<double, N>& a, const std::array<double, N>& b) {
  for (std::size_t i = 0; i < N; ++i) EXPECT_TRUE(SameBits(a[i], b[i])) << i << ": " << a[i] << " vs " << b[i];
}

std::string ErrorOf(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const DecodeError& e) {
    return e.what();
  }
  return "no error";
}

TEST(HalMessages, ImuRoundTripIsExact) {
  hal::ImuSample s;
  s.t_s = 0.1 + 0.2;
  s.t_arrival_s = 1e308;
  s.angular_velocity_radps = {-0.0, kSub, -kSub * 3};
  s.specific_force_mps2 = {kMax, std::numeric_limits<double>::min(), 9.80665};
  const hal::ImuSample d = DecodeImuSample(EncodeImuSample(s));
  EXPECT_TRUE(SameBits(d.t_s, s.t_s));
  EXPECT_TRUE(SameBits(d.t_arrival_s, s.t_arrival_s));
  ExpectSameBits(d.angular_velocity_radps, s.angular_velocity_radps);
  ExpectSameBits(d.specific_force_mps2, s.specific_force_mps2);
}

TEST(HalMessages, NonFiniteValuesSurvive) {
  hal::ImuSample s;
  s.angular_velocity_radps = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                              -std::numeric_limits<double>::infinity()};
  const std::string text = EncodeImuSample(s);
  EXPECT_NE(text.find(R"(["NaN","Infinity","-Infinity"])"), std::string::npos) << text;
  const hal::ImuSample d = DecodeImuSample(text);
  EXPECT_TRUE(std::isnan(d.angular_velocity_radps[0]));
  EXPECT_EQ(d.angular_velocity_radps[1], std::numeric_limits<double>::infinity());
  EXPECT_EQ(d.angular_velocity_radps[2], -std::numeric_limits<double>::infinity());
}

TEST(HalMessages, EncoderTicksAreExactAtTheInt64Limits) {
  hal::WheelEncoderSample s;
  s.t_s = 12.345;
  s.ticks = {std::numeric_limits<std::int64_t>::max(), std::numeric_limits<std::int64_t>::min(), 0, -1};
  const hal::WheelEncoderSample d = DecodeWheelEncoderSample(EncodeWheelEncoderSample(s));
  EXPECT_EQ(d.ticks, s.ticks);
  EXPECT_TRUE(SameBits(d.t_s, s.t_s));
  // One past int64: refused, naming the item.
  const std::string over = R"({"t_s":0,"t_arrival_s":0,"ticks":[9223372036854775808,0,0,0]})";
  EXPECT_EQ(ErrorOf([&] { DecodeWheelEncoderSample(over); }),
            "waco.WheelEncoderSample: field 'ticks[0]' = 9223372036854775808: expected an integer within int64");
  EXPECT_NE(ErrorOf([&] { DecodeWheelEncoderSample(R"({"t_s":0,"t_arrival_s":0,"ticks":[1.5,0,0,0]})"); })
                .find("'ticks[0]' = 1.5"),
            std::string::npos);
}

hal::LidarScan AwkwardScan(std::size_t points) {
  hal::LidarScan scan;
  scan.t_start_s = 100.1;
  scan.t_end_s = 100.19997900440001;
  scan.t_arrival_s = 100.2 + kSub;
  scan.sequence = std::numeric_limits<std::uint32_t>::max();
  std::mt19937 rng(42);   // fixed seed
  std::uniform_real_distribution<float> u(-30.f, 30.f);
  for (std::size_t i = 0; i < points; ++i) {
    hal::LidarPoint p{u(rng), u(rng), u(rng), 255.f, 1e-5f * float(i), static_cast<std::uint8_t>(i % 16)};
    if (i == 0) p.x_m = -0.0f, p.y_m = std::numeric_limits<float>::denorm_min(), p.z_m = std::numeric_limits<float>::max();
    if (i == 1) p.intensity = std::numeric_limits<float>::quiet_NaN(), p.ring = 255;
    scan.points.push_back(p);
  }
  return scan;
}

TEST(HalMessages, LidarRoundTripIsExact) {
  for (std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{2}, std::size_t{3}, std::size_t{1000}}) {
    const hal::LidarScan s = AwkwardScan(n);
    const hal::LidarScan d = DecodeLidarScan(EncodeLidarScan(s));
    EXPECT_TRUE(SameBits(d.t_start_s, s.t_start_s));
    EXPECT_TRUE(SameBits(d.t_end_s, s.t_end_s));
    EXPECT_TRUE(SameBits(d.t_arrival_s, s.t_arrival_s));
    EXPECT_EQ(d.sequence, s.sequence);
    ASSERT_EQ(d.points.size(), n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto& a = s.points[i];
      const auto& b = d.points[i];
      EXPECT_TRUE(SameBits(a.x_m, b.x_m) && SameBits(a.y_m, b.y_m) && SameBits(a.z_m, b.z_m) &&
                  SameBits(a.intensity, b.intensity) && SameBits(a.t_offset_s, b.t_offset_s) && a.ring == b.ring)
          << "point " << i;
    }
  }
}

TEST(HalMessages, LidarIsFoxglovePointCloud) {
  const hal::LidarScan s = AwkwardScan(2);
  const Json j = Json::parse(EncodeLidarScan(s));
  EXPECT_EQ(j["frame_id"], "lidar");
  EXPECT_EQ(j["timestamp"], Json({{"sec", 100}, {"nsec", 100000000}}));
  EXPECT_EQ(j["pose"]["orientation"]["w"], 1.0);
  EXPECT_EQ(j["point_stride"], 21);
  const Json fields = Json::parse(R"([{"name":"x","offset":0,"type":7},{"name":"y","offset":4,"type":7},
      {"name":"z","offset":8,"type":7},{"name":"intensity","offset":12,"type":7},
      {"name":"t_offset_s","offset":16,"type":7},{"name":"ring","offset":20,"type":1}])");
  EXPECT_EQ(j["fields"], fields);
  // The second point, byte for byte: little-endian float32s, then the ring.
  const std::string bytes = common::DecodeBase64(j["data"].get<std::string>()).value();
  ASSERT_EQ(bytes.size(), 42u);
  float x;
  std::memcpy(&x, bytes.data() + 21, 4);
  EXPECT_EQ(x, s.points[1].x_m);
  EXPECT_EQ(static_cast<unsigned char>(bytes[41]), 255);
  const Json schema = Json::parse(LidarScanSchema().text);
  EXPECT_EQ(LidarScanSchema().name, "foxglove.PointCloud");
  for (const char* k : {"timestamp", "frame_id", "pose", "point_stride", "fields", "data", "t_start_s", "sequence"})
    EXPECT_TRUE(schema["properties"].contains(k)) << k;
}

TEST(HalMessages, LidarLayoutOtherThanOursIsRefused) {
  Json j = Json::parse(EncodeLidarScan(AwkwardScan(1)));
  j["point_stride"] = 16;
  EXPECT_EQ(ErrorOf([&] { DecodeLidarScan(j.dump()); }),
            "foxglove.PointCloud: field 'point_stride' = 16: expected 21 (the hal point layout)");
  j = Json::parse(EncodeLidarScan(AwkwardScan(1)));
  j["fields"][5]["type"] = 7;
  EXPECT_NE(ErrorOf([&] { DecodeLidarScan(j.dump()); }).find("field 'fields[5]'"), std::string::npos);
  j = Json::parse(EncodeLidarScan(AwkwardScan(1)));
  j["data"] = "AAAA";   // 3 bytes: not a whole point
  EXPECT_NE(ErrorOf([&] { DecodeLidarScan(j.dump()); }).find("not a whole number of 21-byte points"), std::string::npos);
  j["data"] = "AA*A";
  EXPECT_EQ(ErrorOf([&] { DecodeLidarScan(j.dump()); }), "foxglove.PointCloud: field 'data' is not Base64 (at character 2)");
  j["frame_id"] = "map";
  EXPECT_EQ(ErrorOf([&] { DecodeLidarScan(j.dump()); }), "foxglove.PointCloud: field 'frame_id' = \"map\": expected \"lidar\"");
}

TEST(HalMessages, ArmRoundTripIsExact) {
  hal::ArmJointState s;
  s.t_s = 3.0000000000000004;
  s.position_rad = {-0.0, kSub, M_PI, -M_PI, 1e-300, 6.283185307179586};
  s.velocity_radps = {1, 2, 3, 4, 5, kMax};
  s.torque_Nm = {-kMax, 0.5, 0.25, 0.125, 1e308, -1e-308};
  s.position_mode = false;
  const hal::ArmJointState d = DecodeArmJointState(EncodeArmJointState(s));
  EXPECT_TRUE(SameBits(d.t_s, s.t_s));
  ExpectSameBits(d.position_rad, s.position_rad);
  ExpectSameBits(d.velocity_radps, s.velocity_radps);
  ExpectSameBits(d.torque_Nm, s.torque_Nm);
  EXPECT_FALSE(d.position_mode);
  EXPECT_EQ(ErrorOf([&] { DecodeArmJointState(R"({"t_s":0,"t_arrival_s":0,"position_rad":[0,0,0,0,0,0],
      "velocity_radps":[0,0,0,0,0,0],"torque_Nm":[0,0,0,0,0,0],"position_mode":1})"); }),
            "waco.ArmJointState: field 'position_mode' = 1: expected true or false");
}

TEST(HalMessages, LaserNoReturnsAreNull) {
  hal::LaserDistanceReading r;
  r.t_s = 7.25;
  r.t_arrival_s = 7.2600000000000001;
  r.trigger_id = 4000000000u;
  r.range_m = {std::nullopt, 1.2345678901234567, std::nullopt};
  const std::string text = EncodeLaserDistanceReading(r);
  EXPECT_NE(text.find(R"("range_m":[null,1.2345678901234567,null])"), std::string::npos) << text;
  const hal::LaserDistanceReading d = DecodeLaserDistanceReading(text);
  EXPECT_EQ(d.trigger_id, r.trigger_id);
  EXPECT_FALSE(d.range_m[0]);
  EXPECT_TRUE(SameBits(*d.range_m[1], *r.range_m[1]));
  EXPECT_FALSE(d.range_m[2]);
  r.range_m = {std::nullopt, std::nullopt, std::nullopt};
  const hal::LaserDistanceReading none = DecodeLaserDistanceReading(EncodeLaserDistanceReading(r));
  EXPECT_FALSE(none.range_m[0] || none.range_m[1] || none.range_m[2]);
  EXPECT_EQ(ErrorOf([&] { DecodeLaserDistanceReading(R"({"t_s":0,"t_arrival_s":0,"trigger_id":4294967296,"range_m":[null,null,null]})"); }),
            "waco.LaserDistanceReading: field 'trigger_id' = 4294967296: expected an integer within 0..4294967295");
}

TEST(HalMessages, CommandsRoundTripWithAndWithoutParts) {
  CommandRecord c;
  c.t_s = 55.55;
  c.status = hal::Status::kInvalidCommand;
  EXPECT_FALSE(DecodeCommandRecord(EncodeCommandRecord(c)).commands.wheels);
  EXPECT_FALSE(DecodeCommandRecord(EncodeCommandRecord(c)).commands.arm);
  c.commands.wheels = hal::WheelVelocityCommand{{-0.0, kSub, -1e308, 3.5}};
  hal::ArmCommand arm;
  arm.mode = hal::ArmMode::kTorque;
  arm.position_rad = {1, 2, 3, 4, 5, 6};
  arm.velocity_radps = {-1, -2, -3, -4, -5, std::numeric_limits<double>::infinity()};
  arm.torque_Nm = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  c.commands.arm = arm;
  const CommandRecord d = DecodeCommandRecord(EncodeCommandRecord(c));
  EXPECT_TRUE(SameBits(d.t_s, c.t_s));
  EXPECT_EQ(d.status, hal::Status::kInvalidCommand);
  ASSERT_TRUE(d.commands.wheels && d.commands.arm);
  ExpectSameBits(d.commands.wheels->velocity_radps, c.commands.wheels->velocity_radps);
  EXPECT_EQ(d.commands.arm->mode, hal::ArmMode::kTorque);
  ExpectSameBits(d.commands.arm->position_rad, arm.position_rad);
  ExpectSameBits(d.commands.arm->velocity_radps, arm.velocity_radps);
  ExpectSameBits(d.commands.arm->torque_Nm, arm.torque_Nm);
  EXPECT_EQ(ErrorOf([&] { DecodeCommandRecord(R"({"t_s":0,"wheels":null,"arm":null,"status":"fine"})"); }),
            "waco.Commands: field 'status' = \"fine\": expected a hal status (\"ok\", \"not configured\", "
            "\"not active\", \"invalid command\", \"device error\")");
  EXPECT_EQ(ErrorOf([&] { DecodeCommandRecord(R"({"t_s":0,"arm":null,"status":"ok"})"); }),
            "waco.Commands: field 'wheels' is missing");
  EXPECT_EQ(ErrorOf([&] { DecodeCommandRecord(R"({"t_s":0,"wheels":{"velocity_radps":[1,2,3]},"arm":null,"status":"ok"})"); }),
            "waco.Commands: field 'wheels.velocity_radps' = [1,2,3]: expected an array of 4 items");
}

TEST(HalMessages, TriggerHealthAndReadRoundTrip) {
  const LaserTriggerRecord t{1.5, 77, hal::Status::kDeviceError};
  const LaserTriggerRecord dt = DecodeLaserTriggerRecord(EncodeLaserTriggerRecord(t));
  EXPECT_EQ(dt.trigger_id, 77u);
  EXPECT_EQ(dt.status, hal::Status::kDeviceError);

  DeviceHealthRecord h;
  h.t_s = 2.0;
  h.devices[static_cast<int>(hal::Device::kLidar)] = {hal::DeviceHealth::kStale, "no sweep for 0.5 s \"quoted\"\n"};
  h.devices[static_cast<int>(hal::Device::kArm)] = {hal::DeviceHealth::kHolding, "watchdog"};
  const DeviceHealthRecord dh = DecodeDeviceHealthRecord(EncodeDeviceHealthRecord(h));
  for (int i = 0; i < hal::kNumDevices; ++i) {
    EXPECT_EQ(dh.devices[i].health, h.devices[i].health) << i;
    EXPECT_EQ(dh.devices[i].detail, h.devices[i].detail) << i;
  }
  Json bad = Json::parse(EncodeDeviceHealthRecord(h));
  bad["devices"][2]["health"] = "tired";
  EXPECT_EQ(ErrorOf([&] { DecodeDeviceHealthRecord(bad.dump()); }),
            "waco.DeviceHealth: field 'devices[2].health' = \"tired\": expected ok, stale, fault, emergency_stop or "
            "holding");
  bad = Json::parse(EncodeDeviceHealthRecord(h));
  std::swap(bad["devices"][0], bad["devices"][1]);
  EXPECT_EQ(ErrorOf([&] { DecodeDeviceHealthRecord(bad.dump()); }),
            "waco.DeviceHealth: field 'devices[0].device' = \"base\": expected \"imu\"");

  ReadRecord r;
  r.t_s = 0.01;
  r.status = hal::Status::kNotActive;
  r.imu = 4;
  r.lidar_scans = 1;
  r.arm = true;
  const ReadRecord dr = DecodeReadRecord(EncodeReadRecord(r));
  EXPECT_TRUE(SameBits(dr.t_s, r.t_s));
  EXPECT_EQ(dr.status, hal::Status::kNotActive);
  EXPECT_EQ(dr.imu, 4u);
  EXPECT_EQ(dr.wheel_encoders, 0u);
  EXPECT_EQ(dr.lidar_scans, 1u);
  EXPECT_TRUE(dr.arm);
}

TEST(HalMessages, BrokenTextIsRefusedNamingTheMessage) {
  EXPECT_NE(ErrorOf([] { DecodeImuSample("{\"t_s\": 1,"); }).find("waco.ImuSample: not JSON at byte"), std::string::npos);
  EXPECT_EQ(ErrorOf([] { DecodeImuSample("[1,2]"); }), "waco.ImuSample: field '(message)' = [1,2]: expected an object");
  EXPECT_EQ(ErrorOf([] { DecodeReadRecord(R"({"t_s":null})"); }),
            "waco.HalRead: field 't_s' = null: expected a number (or \"NaN\", \"Infinity\", \"-Infinity\")");
}

TEST(HalMessages, SchemasAreJsonSchemaDocuments) {
  for (const SchemaDoc& d : {ImuSampleSchema(), WheelEncoderSampleSchema(), LidarScanSchema(), ArmJointStateSchema(),
                             LaserDistanceReadingSchema(), CommandRecordSchema(), LaserTriggerRecordSchema(),
                             DeviceHealthRecordSchema(), ReadRecordSchema()}) {
    const Json s = Json::parse(d.text);
    EXPECT_EQ(s["title"], d.name);
    EXPECT_EQ(s["type"], "object");
    EXPECT_EQ(s["$schema"], "https://json-schema.org/draft/2020-12/schema");
    EXPECT_EQ(s["required"].size(), s["properties"].size()) << d.name;
  }
}

}  // namespace
}  // namespace waco::foxglove
