// The emulator's ground-truth channel: every record survives a round trip, and
// a bad line is refused naming what is wrong.

#include "waco/emulator/truth_stream.hpp"

#include <gtest/gtest.h>

namespace waco::emulator {
namespace {

TEST(TruthStream, ATruthSampleRoundTrips) {
  sim::GroundTruth g;
  g.t_s = 12.346;
  g.T_building_base.translation() << 1.5, -2.25, 0.01;
  g.T_building_base.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  g.T_building_ee.translation() << 2, 3, 1;
  g.v_building_base_mps << 0.3, -0.1, 0;
  g.omega_building_base_radps << 0, 0, 0.2;
  g.arm_q_rad = {1, 2, 3, 4, 5, 6};
  g.arm_dq_radps = {0.1, 0, 0, 0, 0, -0.1};
  g.wheel_angle_rad = {10, 11, 12, 13};
  g.marker_compression_m = 0.003;
  g.arm_position_mode = false;
  const std::string line = EncodeTruth(g);
  ASSERT_EQ(line.back(), '\n');
  const TruthRecord r = DecodeTruthLine(line.substr(0, line.size() - 1));
  ASSERT_EQ(r.type, TruthRecord::Type::kTruth);
  EXPECT_DOUBLE_EQ(r.t_s, g.t_s);
  EXPECT_TRUE(r.truth.T_building_base.isApprox(g.T_building_base, 1e-12));
  EXPECT_TRUE(r.truth.T_building_ee.isApprox(g.T_building_ee, 1e-12));
  EXPECT_EQ(r.truth.arm_q_rad, g.arm_q_rad);
  EXPECT_EQ(r.truth.wheel_angle_rad, g.wheel_angle_rad);
  EXPECT_DOUBLE_EQ(r.truth.v_building_base_mps.x(), 0.3);
  EXPECT_DOUBLE_EQ(r.truth.marker_compression_m, 0.003);
  EXPECT_FALSE(r.truth.arm_position_mode);
}

TEST(TruthStream, EventsRoundTrip) {
  sim::DotEvent d{3.5, Eigen::Vector3d(1, 2, 3), "wall_west"};
  TruthRecord r = DecodeTruthLine(EncodeDot(d));
  ASSERT_EQ(r.type, TruthRecord::Type::kDot);
  EXPECT_EQ(r.dot.component, "wall_west");
  EXPECT_DOUBLE_EQ(r.dot.p_building_m.z(), 3.0);
  r = DecodeTruthLine(EncodeContact({4.0, "arm_link_3", "wall_A", 0.002}));
  ASSERT_EQ(r.type, TruthRecord::Type::kContact);
  EXPECT_EQ(r.contact.robot_link, "arm_link_3");
  EXPECT_DOUBLE_EQ(r.contact.penetration_m, 0.002);
  r = DecodeTruthLine(EncodeClearance("base_link", 0.12));
  EXPECT_EQ(r.type, TruthRecord::Type::kClearance);
  EXPECT_EQ(r.body, "base_link");
  r = DecodeTruthLine(EncodeEnd(99.0, "duration"));
  EXPECT_EQ(r.type, TruthRecord::Type::kEnd);
  EXPECT_EQ(r.text, "duration");
}

TEST(TruthStream, BadLinesAreRefusedNamingTheField) {
  auto why = [](const std::string& line) {
    try {
      DecodeTruthLine(line);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(why("not json").find("not JSON"), std::string::npos);
  EXPECT_NE(why("[1,2]").find("not a JSON object"), std::string::npos);
  EXPECT_NE(why(R"({"type":"teleport"})").find("unknown type 'teleport'"), std::string::npos);
  EXPECT_NE(why(R"({"type":"dot","t_s":1,"p":[1,2],"component":"x"})").find("'p' is not 3 numbers"), std::string::npos);
  EXPECT_NE(why(R"({"type":"dot","t_s":"1","p":[1,2,3],"component":"x"})").find("'t_s' is not a number"),
            std::string::npos);
  EXPECT_NE(why(R"({"type":"contact","t_s":1})").find("no field 'link'"), std::string::npos);
}

}  // namespace
}  // namespace waco::emulator
